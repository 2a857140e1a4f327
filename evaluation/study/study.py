"""``slip-bench stiffness``: the paper's numerical stiffness study (its Figures 5 and 6).

Sweeps, on the configured robot: stiffness vs forward speed (touchdown angle from the strategy, and
a fixed angle), vs touchdown angle at a few speeds, and vs touchdown vertical speed; at every point
the numerical ``K_time`` and ``K_sym`` (Newton started from TMM and from HMM), TMM, TMM-implicit,
HMM and ``K_vert``, and the stance-time error of each closed form in the exact integrator.

Writes into ``--out`` (default ``reports/stiffness``): ``points.csv``, ``errors.md`` and PNG figures.
The report is built in a temporary sibling folder and renamed into place, so a crash never leaves
half a report behind.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import time
from pathlib import Path

from tqdm import tqdm

from evaluation.study.study_config import StudyInputs, load_study_inputs
from evaluation.study.study_plots import plot_figure5, plot_figure6
from evaluation.study.study_points import StudyPoint, evaluate_point
from evaluation.study.study_report import errors_markdown, write_points_csv
from slip_common.atomic_io import atomic_directory, check_output_dir
from slip_common.config import add_override_argument, default_config_path, parse_overrides
from slip_model.strategy import touchdown_plan

DEFAULT_OUT_DIR = Path("reports/stiffness")


@dataclasses.dataclass(frozen=True)
class StudyResult:
    """What :func:`run_study` produced.

    Attributes:
        out_dir: the report folder. csv_path: every point. errors_path: the markdown error table.
        plot_paths: the PNG figures. points: the computed points. wall_time_s: seconds spent.
    """

    out_dir: Path
    csv_path: Path
    errors_path: Path
    plot_paths: tuple[Path, ...]
    points: tuple[StudyPoint, ...]
    wall_time_s: float


def study_touchdowns(inputs: StudyInputs) -> list[tuple[str, str, float, float, float]]:
    """Every ``(sweep, curve, touchdown_angle_rad, forward_speed_m_per_s, vertical_speed_m_per_s)`` to compute."""
    study = inputs.study
    vy = study.vertical_speed_m_per_s
    touchdowns = []
    for speed in study.forward_speeds_m_per_s:
        plan = touchdown_plan(speed, inputs.robot, inputs.strategy)
        touchdowns.append(("speed", "strategy", plan.touchdown_angle, speed, vy))
    fixed = math.radians(study.fixed_touchdown_angle_deg)
    touchdowns += [("speed", "fixed", fixed, speed, vy) for speed in study.forward_speeds_m_per_s]
    for speed in study.angle_sweep_speeds_m_per_s:
        touchdowns += [("angle", f"u={speed:g}", angle, speed, vy) for angle in study.angle_sweep_rad]
    vertical_angle = math.radians(study.vertical_sweep_angle_deg)
    vertical_speed_u = study.vertical_sweep_forward_speed_m_per_s
    touchdowns += [
        ("vertical", f"u={vertical_speed_u:g}", vertical_angle, vertical_speed_u, v)
        for v in study.vertical_sweep_m_per_s
    ]
    return touchdowns


def compute_points(inputs: StudyInputs, *, progress: bool = True) -> list[StudyPoint]:
    """Evaluate every study touchdown (see :func:`study_touchdowns`), with a tqdm progress bar."""
    touchdowns = study_touchdowns(inputs)
    return [
        evaluate_point(inputs.robot, sweep, curve, angle, speed, vy, rtol=inputs.study.newton_rtol)
        for sweep, curve, angle, speed, vy in tqdm(touchdowns, desc="stiffness study", unit="pt", disable=not progress)
    ]


def run_study(
    config: StudyInputs | str | Path | None, out_dir: str | Path, *, progress: bool = True, force: bool = False
) -> StudyResult:
    """Run the whole study and write its report atomically into ``out_dir``.

    Args:
        config: the inputs, or a YAML path holding ``strategy``/``study`` (None: defaults).
        out_dir: report folder; must be new or empty, or (with ``force``) a previous slip-bench report,
            which is replaced as a whole when the new report is complete.
        progress: show a tqdm progress bar.
        force: allow replacing a previous slip-bench report (never anything else).

    Returns:
        A :class:`StudyResult` with the final paths.
    """
    inputs = config if isinstance(config, StudyInputs) else load_study_inputs(config)
    out_dir = check_output_dir(out_dir, force=force)  # refuse before the computation, not after
    started = time.perf_counter()
    points = compute_points(inputs, progress=progress)
    with atomic_directory(out_dir, force=force) as staging:
        write_points_csv(points, staging / "points.csv")
        (staging / "errors.md").write_text(errors_markdown(points, inputs))
        plots = plot_figure5(points, staging, fixed_angle_deg=inputs.study.fixed_touchdown_angle_deg)
        plots += plot_figure6(points, staging)
    return StudyResult(
        out_dir=out_dir,
        csv_path=out_dir / "points.csv",
        errors_path=out_dir / "errors.md",
        plot_paths=tuple(out_dir / p.name for p in plots),
        points=tuple(points),
        wall_time_s=time.perf_counter() - started,
    )


def configure_parser(parser: argparse.ArgumentParser) -> None:
    """Add the ``stiffness`` subcommand's options."""
    parser.add_argument(
        "--config", type=Path, default=default_config_path("paper.yaml"),
        help="YAML with strategy and study sections (default: configs/paper.yaml; the robot is the hopper's)",
    )
    parser.add_argument("--out", type=Path, default=DEFAULT_OUT_DIR, help="report folder (default: reports/stiffness)")
    parser.add_argument("--no-progress", action="store_true", help="hide the progress bar")
    parser.add_argument("--force", action="store_true", help="replace a previous slip-bench report at --out")
    add_override_argument(parser, ("strategy", "study", "hopper"))


def run(args: argparse.Namespace) -> int:
    """Run the study from parsed arguments; returns the exit status."""
    inputs = load_study_inputs(args.config, parse_overrides(args.overrides))
    result = run_study(inputs, args.out, progress=not args.no_progress, force=args.force)
    print(f"stiffness study: {len(result.points)} points in {result.wall_time_s:.1f} s -> {result.out_dir}")
    return 0
