"""``slip-bench train``'s command line: one run (:func:`agents.train.train`), or with ``--seeds N`` many
(:mod:`agents.multi_seed`). Why a module of its own: the multi-seed runner calls the trainer, so the
command that chooses between them sits above both."""

from __future__ import annotations

import argparse
import dataclasses
import time
import zipfile
from pathlib import Path

from agents.callbacks import _flat, checkpoint_config
from agents.config import ResidualTrainingConfig, load_training_config
from agents.train import DEFAULT_CONFIG, train
from slip_common.config import ConfigError, add_override_argument, parse_overrides


def configure_parser(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--config", type=Path, default=None,
        help="training YAML (default: configs/ppo_residual.yaml; with --resume, the checkpoint's recorded config)",
    )
    parser.add_argument("--out", type=Path, default=Path("runs/ppo_residual"),
                        help="output folder (with --seeds: the folder of the seed-<seed>/ run folders)")
    parser.add_argument("--resume", type=Path, default=None, metavar="CKPT", help="checkpoint zip to resume from")
    parser.add_argument("--total-timesteps", type=int, default=None, help="override ppo.total_timesteps (hops)")
    parser.add_argument("--seeds", type=int, default=None, metavar="N",
                        help="train N seeds from ppo.seed on, one folder each; rerun to continue (see README)")
    parser.add_argument("--backend", choices=("local", "ray"), default="local", help="where --seeds runs go")
    parser.add_argument("--ray-address", default=None,
                        help="Ray cluster to join (auto, HOST:6379, ray://HOST:10001); private network only")
    parser.add_argument("--workers", type=int, default=1,
                        help="runs at a time (local) or CPUs of the local Ray instance (each run uses ppo.n_envs)")
    parser.add_argument("--no-progress", action="store_true")
    parser.add_argument("--verbose", type=int, default=0)
    parser.add_argument("--force", action="store_true", help="write into a previous training run's --out folder")
    add_override_argument(parser, ("residual", "ppo", "training", "learner", "sac", "robots", "randomization",
                                   "curriculum", "observation"))


def _run_seeds(args: argparse.Namespace, config: ResidualTrainingConfig) -> int:
    from agents.multi_seed import seed_runs, train_seeds
    from slip_common.task_backends import make_backend

    if args.resume is not None:
        raise ConfigError("--seeds continues every run of --out by itself; --resume is for one run")
    if args.workers < 1:
        raise ConfigError(f"--workers must be >= 1, got {args.workers}")
    backend = make_backend(args.backend, workers=args.workers, ray_address=args.ray_address, isolated=True,
                           cpus_per_task=config.ppo.n_envs)
    runs = seed_runs(config, args.out, args.seeds)
    outcomes = train_seeds(runs, backend)
    for outcome in outcomes:
        how = "reused" if outcome.reused else (f"resumed from {outcome.resumed_from}" if outcome.resumed_from else "")
        line = f"seed {outcome.seed}: {outcome.status}" + (f" ({how})" if how else "")
        print(line + (f": {outcome.error}" if outcome.error else "") + f"  {outcome.run_dir}")
    failed = [o for o in outcomes if o.status != "finished"]
    print(f"{len(outcomes) - len(failed)} of {len(outcomes)} runs finished on {backend.describe()}")
    return 1 if failed else 0


def run(args: argparse.Namespace) -> int:
    if args.verbose < 0:
        raise ConfigError(f"--verbose must be >= 0, got {args.verbose}")
    if args.seeds is None and (args.backend != "local" or args.ray_address is not None or args.workers != 1):
        raise ConfigError("--backend, --ray-address and --workers go with --seeds N")
    recorded = None
    if args.resume is not None and args.config is None and args.resume.is_file() and zipfile.is_zipfile(args.resume):
        recorded = checkpoint_config(args.resume)
    overrides = parse_overrides(args.overrides)
    if recorded is not None and overrides:
        recorded = load_training_config(None, {**_flat(recorded), **overrides})
    config = recorded or load_training_config(args.config if args.config is not None else DEFAULT_CONFIG, overrides)
    if args.total_timesteps is not None:
        config = dataclasses.replace(config, ppo=dataclasses.replace(config.ppo, total_timesteps=args.total_timesteps))
    started = time.perf_counter()
    if args.seeds is not None:
        code = _run_seeds(args, config)
        print(f"{time.perf_counter() - started:.0f} s wall time")
        return code
    final = train(config, args.out, resume=args.resume,
                  progress=not args.no_progress, verbose=args.verbose, force=args.force)
    print(f"saved {final} after {time.perf_counter() - started:.0f} s wall time")
    return 0
