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

from evaluation.runs.config import load_evaluation_file
from evaluation.runs.evaluate import DEFAULT_CONFIG, ENV_SECTIONS, evaluate
from evaluation.runs.report import metrics_table
from evaluation.shared.metrics import LOAD_METRIC_NAMES
from evaluation.study.study_config import load_study_inputs
from slip_common.atomic_io import atomic_write_text, claim_output_dir
from slip_common.config import (
    add_override_argument,
    check_override_sections,
    default_config_path,
    parse_overrides,
    split_overrides,
)

PROFILES = ("paper", "ultra", "braking")
#: The sections ``slip-bench run`` takes overrides for: the evaluation file's, the study's, the env's.
RUN_SECTIONS = ("policy", "evaluation", "study", *ENV_SECTIONS)


def configure_parser(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--out", type=Path, default=Path("reports"), help="report folder (default: reports)")
    parser.add_argument("--seeds", type=int, default=None, help="seeds per evaluation (default: config)")
    parser.add_argument("--resume", action="store_true", help="reuse finished runs of an interrupted evaluation")
    parser.add_argument("--no-progress", action="store_true")
    parser.add_argument("--force", action="store_true", help="write again into a previous `slip-bench run` folder")
    add_override_argument(parser, RUN_SECTIONS)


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
    from evaluation.study.study import run_study

    force = bool(args.force or args.resume)
    out = claim_output_dir(args.out, force=force, kind="run")
    started = time.perf_counter()
    overrides = parse_overrides(args.overrides)
    check_override_sections(overrides, RUN_SECTIONS)
    env_overrides, file_overrides = split_overrides(overrides, ENV_SECTIONS)
    study_overrides, file_overrides = split_overrides(file_overrides, ("study",))
    loaded = load_evaluation_file(DEFAULT_CONFIG, file_overrides)
    strategy_and_robot = {k: v for k, v in env_overrides.items() if str(k).startswith(("strategy.", "hopper."))}
    study_inputs = load_study_inputs(default_config_path("paper.yaml"), {**study_overrides, **strategy_and_robot})
    run_study(study_inputs, out / "stiffness", progress=not args.no_progress, force=force)
    config = loaded.evaluation
    config = dataclasses.replace(config, policies=available_policies(config.policies))
    if args.seeds is not None:
        config = dataclasses.replace(config, seeds=args.seeds)
    sections = []
    for profile in PROFILES:
        target = out / f"evaluation-{profile}"
        metrics = evaluate(dataclasses.replace(config, profile=profile), target, gains=loaded.policy,
                           env_kwargs=env_overrides, resume=args.resume, progress=not args.no_progress, force=force)
        sections.append(
            f"## Evaluation: profile `{profile}`\n\n[full report](evaluation-{profile}/report.md)\n\n"
            f"{metrics_table(metrics)}\n\nLoads and energy:\n\n{metrics_table(metrics, LOAD_METRIC_NAMES)}\n"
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
