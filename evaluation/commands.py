"""``slip-bench evaluate``: policies x one speed profile x seeds -> a report folder."""

from __future__ import annotations

import argparse
import dataclasses
import shutil
from pathlib import Path

from baselines.config import ConfigError, default_config_path
from evaluation.config import EvaluationConfig, load_evaluation_config
from evaluation.registry import known_policies
from evaluation.report import metrics_table, write_report
from evaluation.runner import make_specs, run_all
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
    parser.add_argument("--model", type=Path, default=None, help="ppo-residual model zip (default: the shipped one)")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")


def resolve_config(args: argparse.Namespace) -> tuple[EvaluationConfig, Path | None]:
    """The evaluation config from ``--config`` (or the repo default) with command-line overrides."""
    path = args.config if args.config is not None else DEFAULT_CONFIG
    config = load_evaluation_config(path)
    overrides: dict = {}
    if args.policies:
        overrides["policies"] = tuple(p.strip() for p in args.policies.split(",") if p.strip())
    if args.profile:
        overrides["profile"] = args.profile
    if args.seeds is not None:
        overrides["seeds"] = args.seeds
    if args.workers is not None:
        overrides["workers"] = args.workers
    return dataclasses.replace(config, **overrides), path


def evaluate(
    config: EvaluationConfig,
    out_dir: Path,
    *,
    policy_config_path: Path | None = None,
    resume: bool = False,
    progress: bool = True,
    model_path: Path | None = None,
) -> dict:
    """Run the evaluation of ``config`` and write its report into ``out_dir``; returns the metrics."""
    from slip_env.profiles import make_profile

    # Fail on a bad name before any run starts.
    make_profile(config.profile)
    unknown = [p for p in config.policies if p not in known_policies()]
    if unknown:
        raise ConfigError(f"unknown policy name(s) {unknown}; known: {', '.join(known_policies())}")
    cache_dir = out_dir.with_name(f".{out_dir.name}.runs")
    if not resume:
        shutil.rmtree(cache_dir, ignore_errors=True)
    seeds = range(config.first_seed, config.first_seed + config.seeds)
    specs = make_specs(
        config.policies, config.profile, seeds,
        policy_config_path=str(policy_config_path) if policy_config_path else None,
        model_path=str(model_path) if model_path else None,
    )
    logs = run_all(specs, cache_dir, workers=config.workers, progress=progress)
    notes = (
        f"Profile `{config.profile}`, seeds {list(seeds)}, policies {', '.join(config.policies)}. "
        f"Settled RMSE skips {config.settle_hops} hops after each target change; steady state is the last "
        f"{config.steady_window_hops} hops of a segment; a speed is held within {config.top_speed_tolerance:.0%}."
    )
    metrics = write_report(
        logs, out_dir, title=f"Evaluation on profile `{config.profile}`",
        settings=config.metric_settings, notes=notes,
    )
    shutil.rmtree(cache_dir, ignore_errors=True)
    return metrics


def run(args: argparse.Namespace) -> int:
    config, path = resolve_config(args)
    out_dir = args.out if args.out is not None else Path("reports") / f"evaluation-{config.profile}"
    if args.model is not None and not args.model.is_file():
        raise ConfigError(f"--model: no such model file: {args.model}")
    metrics = evaluate(config, out_dir, policy_config_path=path, resume=args.resume, progress=not args.no_progress,
                       model_path=args.model)
    print(f"wrote {out_dir / 'report.md'}\n")
    print(metrics_table(metrics))
    return 0
