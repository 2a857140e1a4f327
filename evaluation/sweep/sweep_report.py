"""The sweep report: ``sweep.csv``, ``summary.md`` and one robustness heatmap PNG per policy.

A heatmap has target speed across and a robot parameter down (leg rest length, body mass); its colour
is the mean share of the ``hops`` a cell survived, its number the mean hops survived (over seeds). A
panel is the slice of the grid through the nominal value of the other parameter when the grid has it,
else the mean over that parameter (its title says which).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from evaluation.sweep.sweep_config import SweepFile, nominal_config
from evaluation.sweep.sweep_rows import Row, SweepOutcome, format_csv
from slip_common.atomic_io import atomic_directory

#: The robot parameters a heatmap can run down: column, grid key, label, unit.
AXES: dict[str, tuple[str, str, str, str]] = {
    "leg": ("leg_rest_length_m", "leg_rest_lengths_m", "leg rest length", "m"),
    "mass": ("mass_kg", "masses_kg", "body mass", "kg"),
}


def _of(rows: Sequence[Row], policy: str) -> list[Row]:
    return [row for row in rows if row["policy"] == policy]


def _close(a: float, b: float) -> bool:
    return math.isclose(a, b, rel_tol=1e-9, abs_tol=1e-12)


def heatmap_grid(rows: Sequence[Row], policy: str, axis: str, config: SweepFile) -> tuple[np.ndarray, str]:
    """Mean hops survived of ``policy``: one row per value of ``axis`` (as listed), one column per speed.

    NaN where the grid has no cell. Returns the matrix and the panel's note (which slice it shows).
    """
    column, key, _, _ = AXES[axis]
    other = AXES["mass" if axis == "leg" else "leg"]
    nominal = getattr(nominal_config(config).hopper, other[0])
    cells = _of(rows, policy)
    sliced = [row for row in cells if _close(float(row[other[0]]), nominal)]
    if sliced:
        cells, note = sliced, f"at {other[2]} {nominal:g} {other[3]}"
    else:
        note = f"mean over {other[2]}"
    values, speeds = getattr(config.sweep, key), config.sweep.speeds_m_per_s
    grid = np.full((len(values), len(speeds)), np.nan)
    for i, value in enumerate(values):
        for j, speed in enumerate(speeds):
            hops = [float(row["hops_survived"]) for row in cells
                    if _close(float(row[column]), value) and _close(float(row["speed_m_per_s"]), speed)]
            if hops:
                grid[i, j] = float(np.mean(hops))
    return grid, note


def plot_heatmaps(rows: Sequence[Row], policy: str, config: SweepFile, path: Path) -> None:
    """``policy``'s hops survived over speed x leg length and speed x mass, in one PNG."""
    sweep = config.sweep
    speeds = sweep.speeds_m_per_s
    heights = [len(getattr(sweep, AXES[a][1])) for a in AXES]
    size = (3.0 + 0.7 * len(speeds), 1.2 + 0.4 * sum(heights) + 1.0 * len(AXES))
    fig = Figure(figsize=size, layout="constrained")
    axes = fig.subplots(len(AXES), 1, gridspec_kw={"height_ratios": heights}, squeeze=False)
    image = None
    for ax, axis in zip(axes[:, 0], AXES, strict=True):
        grid, note = heatmap_grid(rows, policy, axis, config)
        _, key, label, unit = AXES[axis]
        image = ax.imshow(grid / sweep.hops, cmap="RdYlGn", vmin=0.0, vmax=1.0, aspect="auto", origin="lower")
        for (i, j), hops in np.ndenumerate(grid):
            if np.isfinite(hops):
                ax.text(j, i, f"{hops:.0f}" if hops == int(hops) else f"{hops:.1f}", ha="center", va="center",
                        fontsize=8)
        ax.set_xticks(range(len(speeds)), [f"{s:g}" for s in speeds])
        ax.set_yticks(range(len(getattr(sweep, key))), [f"{v:g}" for v in getattr(sweep, key)])
        ax.set_ylabel(f"{label} ({unit})")
        ax.set_title(f"{label}, {note}", fontsize=9)
    axes[-1, 0].set_xlabel("target speed (m/s)")
    fig.suptitle(f"{policy}: hops survived of {sweep.hops} (green: never fell)", fontsize=10)
    fig.colorbar(image, ax=axes[:, 0].tolist(), label="share of hops survived")
    fig.savefig(path, dpi=110)


def _robot_label(leg: float, mass: float, config: SweepFile) -> str:
    nominal = nominal_config(config).hopper
    parts = []
    if not _close(leg, nominal.leg_rest_length_m):
        parts.append(f"L {leg:g} m")
    if not _close(mass, nominal.mass_kg):
        parts.append(f"m {mass:g} kg")
    return ", ".join(parts) or "nominal"


def where_it_falls(rows: Sequence[Row], policy: str, config: SweepFile) -> str:
    """The robots and speeds at which ``policy`` fell in any seed, e.g. ``"L 0.45 m: 13, 15 m/s"``."""
    falls: dict[tuple[float, float], list[float]] = {}
    for row in _of(rows, policy):
        if row["fell"] == "1":
            speeds = falls.setdefault((float(row["leg_rest_length_m"]), float(row["mass_kg"])), [])
            speed = float(row["speed_m_per_s"])
            if speed not in speeds:
                speeds.append(speed)
    if not falls:
        return "never fell"
    return "; ".join(
        f"{_robot_label(leg, mass, config)}: {', '.join(f'{s:g}' for s in sorted(speeds))} m/s"
        for (leg, mass), speeds in sorted(falls.items())
    )


def _mean(values: list[float]) -> float:
    finite = [v for v in values if math.isfinite(v)]
    return float(np.mean(finite)) if finite else math.nan


def _fmt(value: float, spec: str) -> str:
    return "n/a" if math.isnan(value) else format(value, spec)


def summary_table(rows: Sequence[Row], config: SweepFile) -> str:
    """Markdown table, one row per policy: falls, hops survived, tracking of the surviving cells, cost, where."""
    header = (
        "| policy | cells | fell | hops survived (mean) | settled speed RMSE, cells that held (m/s) "
        "| stance-time err, held | sweep angle, held (deg) | cell wall time (s) | where it falls |"
    )
    lines = [header, "|---|---|---|---|---|---|---|---|---|"]
    for policy in config.sweep.policies:
        cells = _of(rows, policy)
        held = [row for row in cells if row["fell"] == "0"]
        fell = len(cells) - len(held)
        lines.append(
            f"| {policy} | {len(cells)} | {fell} ({fell / max(len(cells), 1):.0%}) "
            f"| {_mean([float(r['hops_survived']) for r in cells]):.1f} of {config.sweep.hops} "
            f"| {_fmt(_mean([float(r['speed_rmse_settled_m_per_s']) for r in held]), '.3f')} "
            f"| {_fmt(100 * _mean([float(r['stance_time_error']) for r in held]), '.1f')} % "
            f"| {_fmt(math.degrees(_mean([float(r['sweep_angle_mean_rad']) for r in held])), '.1f')} "
            f"| {_fmt(_mean([float(r['wall_time_s']) for r in cells]), '.2f')} "
            f"| {where_it_falls(rows, policy, config)} |"
        )
    return "\n".join(lines)


def text_heatmap(rows: Sequence[Row], policy: str, axis: str, config: SweepFile) -> str:
    """The heatmap of :func:`heatmap_grid` as a markdown table (hops survived; bold where it fell)."""
    grid, note = heatmap_grid(rows, policy, axis, config)
    _, key, label, unit = AXES[axis]
    speeds = config.sweep.speeds_m_per_s
    lines = [
        f"{label} ({unit}) down, target speed (m/s) across, {note}:",
        "",
        f"| {label} | " + " | ".join(f"{s:g}" for s in speeds) + " |",
        "|---|" + "---|" * len(speeds),
    ]
    for value, values in zip(getattr(config.sweep, key), grid, strict=True):
        cells = []
        for hops in values:
            text = "" if not np.isfinite(hops) else (f"{hops:.0f}" if hops == int(hops) else f"{hops:.1f}")
            cells.append(f"**{text}**" if text and hops < config.sweep.hops else text)
        lines.append(f"| {value:g} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def write_sweep_report(outcome: SweepOutcome, config: SweepFile, *, force: bool, command: str) -> None:
    """Write ``sweep.csv``, ``summary.md`` and ``heatmap_POLICY.png`` into ``outcome.out_dir``, whole or not at all."""
    sweep, rows = config.sweep, outcome.rows
    nominal = nominal_config(config).hopper
    with atomic_directory(outcome.out_dir, force=force) as staging:
        (staging / "sweep.csv").write_text(format_csv(rows))
        figures = []
        for policy in sweep.policies:
            name = f"heatmap_{policy}.png"
            plot_heatmaps(rows, policy, config, staging / name)
            figures.append(
                f"### {policy}\n\n![{policy}]({name})\n\n{text_heatmap(rows, policy, 'leg', config)}\n\n"
                f"{text_heatmap(rows, policy, 'mass', config)}\n"
            )
        cost = _mean([float(r["wall_time_s"]) for r in rows])
        computed = outcome.computed
        rate = f"{outcome.elapsed_s / computed:.2f} s of wall time per cell run here" if computed else "no cell run"
        body = (
            f"# Robustness sweep\n\n"
            f"Made by `{command}` (config `{config.path or 'defaults'}`) on {outcome.backend}: "
            f"{len(rows)} cells ({computed} run here, {outcome.reused} reused), {outcome.elapsed_s:.0f} s; {rate}; "
            f"one cell costs {cost:.2f} s on one core (mean cell wall time).\n\n"
            f"Each cell: one policy at a constant target speed for {sweep.hops} hops from `reset(seed)` "
            f"(seeds {list(sweep.seed_values)}); settled RMSE skips the first {sweep.settle_hops} hops. Robots "
            f"(`grid: {sweep.grid}`) around the nominal leg {nominal.leg_rest_length_m:g} m and mass "
            f"{nominal.mass_kg:g} kg; with the leg scale {', '.join(sweep.scale_with_leg) or 'nothing'}. "
            f"Every cell's row is in [sweep.csv](sweep.csv) (columns: `evaluation/sweep/sweep_rows.py`).\n\n"
            f"## Per policy (tracking figures over the cells that did not fall)\n\n{summary_table(rows, config)}\n\n"
            f"## Maps (hops survived of {sweep.hops}; bold: fell)\n\n" + "\n".join(figures)
        )
        (staging / "summary.md").write_text(body)
