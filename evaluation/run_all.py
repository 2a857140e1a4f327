"""``slip-bench run``: the project's main job on its defaults, into one report folder.

1. the paper's numerical stiffness study (``stiffness/``),
2. the evaluation of every policy on the paper's multistep profile (``evaluation-paper/``), on
   the ultra-high-speed profile 1 -> 15 m/s (``evaluation-ultra/``) and on the braking profile
   15 -> 1 m/s (``evaluation-braking/``),
3. ``index.md`` linking every table and plot.

``--out`` must be new or empty; a folder a previous ``slip-bench run`` made is written again only with
``--force`` or ``--resume`` (both replace only the reports it made), and anything else is refused.
"""

from __future__ import annotations

import argparse
import dataclasses
import time
from pathlib import Path

from evaluation.commands import DEFAULT_CONFIG, evaluate
from evaluation.config import load_evaluation_config
from evaluation.report import metrics_table
from slip_common.atomic_io import atomic_write_text, claim_output_dir
from slip_common.config import default_config_path

PROFILES = ("paper", "ultra", "braking")


def configure_parser(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--out", type=Path, default=Path("reports"), help="report folder (default: reports)")
    parser.add_argument("--seeds", type=int, default=None, help="seeds per evaluation (default: config)")
    parser.add_argument("--resume", action="store_true", help="reuse finished runs of an interrupted evaluation")
    parser.add_argument("--no-progress", action="store_true")
    parser.add_argument("--force", action="store_true", help="write again into a previous `slip-bench run` folder")


def available_policies(requested: tuple[str, ...]) -> tuple[str, ...]:
    """The requested policies plus the shipped learned policy, when its model file is present."""
    try:
        from agents.residual_policy import shipped_model_path
    except ImportError:
        return requested
    path = shipped_model_path()
    if path.is_file() and "ppo-residual" not in requested:
        return (*requested, "ppo-residual")
    return requested


def run(args: argparse.Namespace) -> int:
    from evaluation.study import run_study

    force = bool(args.force or args.resume)
    out = claim_output_dir(args.out, force=force, kind="run")
    started = time.perf_counter()
    run_study(default_config_path("paper.yaml"), out / "stiffness", progress=not args.no_progress, force=force)
    config_path = DEFAULT_CONFIG
    config = load_evaluation_config(config_path)
    config = dataclasses.replace(config, policies=available_policies(config.policies))
    if args.seeds is not None:
        config = dataclasses.replace(config, seeds=args.seeds)
    sections = []
    for profile in PROFILES:
        target = out / f"evaluation-{profile}"
        metrics = evaluate(dataclasses.replace(config, profile=profile), target, policy_config_path=config_path,
                           resume=args.resume, progress=not args.no_progress, force=force)
        sections.append(
            f"## Evaluation: profile `{profile}`\n\n[full report](evaluation-{profile}/report.md)\n\n"
            f"{metrics_table(metrics)}\n"
        )
    elapsed = time.perf_counter() - started
    stiffness_table = (out / "stiffness" / "errors.md").read_text()
    index = (
        "# slip-bench report\n\n"
        f"Made by `slip-bench run` in {elapsed:.0f} s.\n\n"
        "## Stiffness study (the paper's Figures 5 and 6)\n\n"
        "[error table](stiffness/errors.md) · [folder](stiffness/)\n\n"
        f"{stiffness_table}\n\n" + "\n".join(sections)
    )
    atomic_write_text(out / "index.md", index)
    print(f"wrote {out / 'index.md'} in {elapsed:.0f} s")
    return 0
