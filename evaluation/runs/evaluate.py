"""``slip-bench evaluate``: policies x one speed profile x seeds -> a report folder.

The report folder is the tool's: ``--out`` must be new (or an empty folder); a previous slip-bench
report there is replaced only with ``--force``, and a user's file or folder is never touched. Runs are
cached in the hidden sibling ``.NAME.runs`` until the report is written, so ``--resume`` continues an
interrupted evaluation (each cached run is reused only if everything that determines it is unchanged).
"""

from __future__ import annotations

import argparse
import dataclasses
from pathlib import Path
from typing import Any

from baselines.policies import PolicyConfig
from baselines.registry import known_policies
from evaluation.runs.config import SECTIONS, EvaluationConfig, load_evaluation_file
from evaluation.runs.report import metrics_table, write_report
from evaluation.runs.run_spec import make_specs
from evaluation.runs.runner import run_all
from evaluation.shared.model_file import check_model_file
from evaluation.shared.work_dirs import prepare_cache_dir, remove_cache
from slip_common.atomic_io import check_output_dir
from slip_common.config import (
    ConfigError,
    add_override_argument,
    check_override_sections,
    default_config_path,
    parse_overrides,
    split_overrides,
)
from slip_env.config import load_hopper_config
from slip_env.profiles import PROFILES

DEFAULT_CONFIG = default_config_path("evaluation.yaml")


def configure_parser(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--config", type=Path, default=None, help=f"evaluation YAML (default: {DEFAULT_CONFIG})")
    parser.add_argument("--policies", default=None, help=f"comma-separated, from: {', '.join(known_policies())}")
    parser.add_argument("--profile", default=None, help=f"speed profile name ({', '.join(PROFILES)})")
    parser.add_argument("--seeds", type=int, default=None, help="number of seeds")
    parser.add_argument("--workers", type=int, default=None, help="parallel runs (default: config)")
    parser.add_argument("--out", type=Path, default=None, help="report folder (default: reports/evaluation-PROFILE)")
    parser.add_argument("--resume", action="store_true", help="reuse the finished runs of an interrupted evaluation")
    parser.add_argument("--model", type=Path, default=None,
                        help="the learned policies' model zip (default: each one's shipped model)")
    parser.add_argument("--force", action="store_true", help="replace a previous slip-bench report at --out")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    add_override_argument(parser, (*SECTIONS, *ENV_SECTIONS))


#: The env's sections: an override of theirs on the command line goes to every run's env.
ENV_SECTIONS = ("hopper", "controller", "env", "strategy")


def resolve_config(args: argparse.Namespace) -> tuple[EvaluationConfig, PolicyConfig, dict[str, Any]]:
    """``(evaluation, gains, env overrides)`` from ``--config`` (or the repo default) and the command line."""
    path = args.config if args.config is not None else DEFAULT_CONFIG
    overrides = parse_overrides(getattr(args, "overrides", []))
    check_override_sections(overrides, (*SECTIONS, *ENV_SECTIONS))
    env_overrides, file_overrides = split_overrides(overrides, ENV_SECTIONS)
    loaded = load_evaluation_file(path, file_overrides)
    if env_overrides:
        load_hopper_config(None, env_overrides)  # fail on a bad env override before any run
    config = loaded.evaluation
    overrides: dict = {}
    if args.policies:
        overrides["policies"] = tuple(p.strip() for p in args.policies.split(",") if p.strip())
    if args.profile:
        overrides["profile"] = args.profile
    if args.seeds is not None:
        overrides["seeds"] = args.seeds
    if args.workers is not None:
        overrides["workers"] = args.workers
    return dataclasses.replace(config, **overrides), loaded.policy, env_overrides


def evaluate(
    config: EvaluationConfig,
    out_dir: Path,
    *,
    gains: PolicyConfig | None = None,
    env_kwargs: dict[str, Any] | None = None,
    resume: bool = False,
    progress: bool = True,
    model_path: Path | None = None,
    force: bool = False,
) -> dict:
    """Run the evaluation of ``config`` and write its report into ``out_dir``; returns the metrics.

    Raises :class:`slip_common.atomic_io.OutputError` before any run if ``out_dir`` may not be written
    (see the module doc). On an error the run cache is kept only if it holds finished runs; on Ctrl-C
    it is kept for ``resume``.
    """
    from slip_env.profiles import make_profile

    # Fail on a bad name or a refused output folder before any run starts.
    make_profile(config.profile)
    unknown = [p for p in config.policies if p not in known_policies()]
    if unknown:
        raise ConfigError(f"unknown policy name(s) {unknown}; known: {', '.join(known_policies())}")
    if model_path is not None:
        check_model_file(model_path)
    out_dir = check_output_dir(out_dir, force=force)
    cache_dir = out_dir.with_name(f".{out_dir.name}.runs")
    if not resume:
        remove_cache(cache_dir)
    seeds = range(config.first_seed, config.first_seed + config.seeds)
    specs = make_specs(
        config.policies, config.profile, seeds, env_kwargs=env_kwargs, gains=gains,
        model_path=str(model_path) if model_path else None,
    )
    prepare_cache_dir(cache_dir)
    try:
        logs = run_all(specs, cache_dir, workers=config.workers, progress=progress)
    except Exception:
        if not any(cache_dir.glob("*.csv")):
            remove_cache(cache_dir)  # nothing to resume: leave no empty folder behind
        raise
    notes = (
        f"Profile `{config.profile}`, seeds {list(seeds)}, policies {', '.join(config.policies)}. "
        f"Settled RMSE skips {config.settle_hops} hops after each target change; steady state is the last "
        f"{config.steady_window_hops} hops of a segment; a speed is held within {config.top_speed_tolerance:.0%}."
    )
    metrics = write_report(
        logs, out_dir, title=f"Evaluation on profile `{config.profile}`",
        settings=config.metric_settings, notes=notes, force=force,
    )
    remove_cache(cache_dir)
    return metrics


def run(args: argparse.Namespace) -> int:
    config, gains, env_overrides = resolve_config(args)
    out_dir = args.out if args.out is not None else Path("reports") / f"evaluation-{config.profile}"
    metrics = evaluate(config, out_dir, gains=gains, env_kwargs=env_overrides, resume=args.resume,
                       progress=not args.no_progress, model_path=args.model, force=args.force)
    print(f"wrote {out_dir / 'report.md'}\n")
    print(metrics_table(metrics))
    return 0
