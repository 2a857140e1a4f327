"""The robustness report: ``robustness.csv``, ``summary.md``, ``per_speed.md``, ``summary.json`` and
``fall_rate.png``, written whole.

Per disturbance (or mix): the fall rate against magnitude per policy (pooled over speeds and seeds, with
95 % Wilson intervals), McNemar's p against tmm on the paired runs and the median hop of the fall, the
settled speed RMSE of the runs that held, and the largest magnitude each policy survives at each speed
(every seed held there and at every smaller magnitude); ``per_speed.md`` gives the paired table at each
target speed. Every table is at most 9 columns wide.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.figure import Figure

from evaluation.robustness.robustness_cells import ROBUSTNESS_COLUMNS
from evaluation.robustness.robustness_config import PAIRED_BASELINE, RobustnessFile
from evaluation.robustness.robustness_stats import summary
from evaluation.shared.grid_job import GridOutcome
from evaluation.shared.journal import format_rows
from slip_common.atomic_io import atomic_directory

#: Per disturbance: its label, the unit shown and the factor from the keyword's unit to it.
DISPLAY: dict[str, tuple[str, str, float]] = {
    "terrain_step_std_m": ("ground height std", "cm", 100.0),
    "push_impulse_n_s": ("push impulse", "N s", 1.0),
    "observation_noise_std": ("observation noise std", "%", 100.0),
    "stiffness_error_std": ("spring error std", "%", 100.0),
    "touchdown_angle_error_std_deg": ("touchdown angle error std", "deg", 1.0),
    "random_walk_std_m": ("rolling ground (random walk) std", "cm", 100.0),
    "curb_down_m": ("curb down", "cm", 100.0),
    "curb_up_m": ("curb up", "cm", 100.0),
    "stairs_m": ("stairs (5 up, 5 down) rise", "cm", 100.0),
}


#: A finished benchmark: its rows in grid order, what this invocation ran, and how long it took.
RobustnessOutcome = GridOutcome


def display(disturbance: str) -> tuple[str, str, float]:
    """Label, unit shown and factor of a family: :data:`DISPLAY`, or a named mix at magnitude 1 (x 1)."""
    return DISPLAY.get(disturbance, (f"{disturbance} mix", "x", 1.0))


def _show(disturbance: str, magnitude: float | None) -> str:
    if magnitude is None:
        return "fell undisturbed"
    return f"{magnitude * display(disturbance)[2]:g}"


def _p(point: dict[str, Any], policy: str) -> str:
    test = point["mcnemar"]
    if policy == PAIRED_BASELINE:
        return "(baseline)"
    if test is None or not test["pairs"]:
        return "n/a"
    return f"{test['p']:.3g} ({test['b']} / {test['c']})"


def _hops(point: dict[str, Any]) -> str:
    fall = point["hops_to_fall"]
    return "-" if not fall["falls"] else f"{fall['median_hop']:g} ({fall['falls']})"


#: The header of a paired table after its first two columns (the table is 6 wide).
PAIRED_HEAD = (f"falls / runs | fall rate [95 % Wilson] | McNemar p vs {PAIRED_BASELINE} (b / c) | "
               f"median hop of the fall (falls) |")


def _paired_cells(point: dict[str, Any], policy: str) -> str:
    return f"{point['falls']} / {point['runs']} | {_rate(point)} | {_p(point, policy)} | {_hops(point)} |"


def paired_table(stats: dict[str, Any], disturbance: str) -> str:
    """The pooled paired table of one family: a row per disturbed magnitude and row policy (falls / runs,
    rate [Wilson], McNemar p vs tmm with b / c, median hop of the fall)."""
    entry = stats["disturbances"][disturbance]
    label, unit, _ = display(disturbance)
    lines = [f"| {label} ({unit}) | policy | {PAIRED_HEAD}", "|---|---|---|---|---|---|"]
    count = len(next(iter(entry["curves"].values())))
    for k in range(1, count):
        for policy, points in entry["curves"].items():
            shown = _show(disturbance, points[k]["magnitude"])
            lines.append(f"| {shown} | {policy} | {_paired_cells(points[k], policy)}")
    return "\n".join(lines)


def per_speed_tables(stats: dict[str, Any], config: RobustnessFile) -> str:
    """``per_speed.md``: per family and magnitude (the undisturbed point once), a row per target speed and
    row policy: falls / runs, rate [Wilson], McNemar p vs tmm (b / c), median hop of the fall."""
    speeds = [f"{s:g}" for s in config.robustness.speeds_m_per_s]
    lines = ["# Robustness benchmark: paired statistics per target speed", "",
             f"Runs pair on (disturbance, magnitude, speed, seed): every policy meets the same seeded disturbance "
             f"sequence. b: the policy fell and {PAIRED_BASELINE} held; c: the reverse; p: exact two-sided McNemar "
             f"(binomial on b of b + c). The hop of a fall counts the hops finished before it.", ""]
    blocks = [("undisturbed", None, 0)]
    for disturbance, entry in stats["disturbances"].items():
        count = len(next(iter(entry["curves"].values())))
        blocks += [(disturbance, disturbance, k) for k in range(1, count)]
    for title, disturbance, k in blocks:
        family = disturbance or next(iter(stats["disturbances"]))
        by_speed = stats["disturbances"][family]["curves_by_speed"]
        if disturbance is None:
            lines += ["## Undisturbed", ""]
        else:
            label, unit, _ = display(disturbance)
            magnitude = next(iter(by_speed.values()))[speeds[0]][k]["magnitude"]
            lines += [f"## {label} {_show(disturbance, magnitude)} {unit} (`{title}`)", ""]
        lines += [f"| speed (m/s) | policy | {PAIRED_HEAD}", "|---|---|---|---|---|---|"]
        for speed in speeds:
            for policy, points in by_speed.items():
                lines.append(f"| {speed} | {policy} | {_paired_cells(points[speed][k], policy)}")
        lines.append("")
    return "\n".join(lines)


def _rate(point: dict[str, Any]) -> str:
    low, high = point["fall_rate_ci95"]
    return f"{point['fall_rate']:.0%} [{low:.0%}, {high:.0%}]"


def _rmse(value: float) -> str:
    return "n/a" if math.isnan(value) else f"{value:.2f}"


def disturbance_tables(stats: dict[str, Any], config: RobustnessFile, disturbance: str) -> str:
    """The markdown of one disturbance: fall rates, settled RMSE of the held runs, largest magnitude held."""
    grid = config.robustness
    label, unit, _ = display(disturbance)
    entry = stats["disturbances"][disturbance]
    magnitudes = [p["magnitude"] for p in next(iter(entry["curves"].values()))]
    head = " | ".join(_show(disturbance, m) for m in magnitudes)
    lines = [
        f"### {label} (`{disturbance}`, {unit})",
        "",
        f"Fall rate [95 % Wilson interval] over {len(grid.speeds_m_per_s)} speeds x {grid.seeds} seeds, by {label} "
        f"({unit}):",
        "",
        f"| policy | {head} |",
        "|---|" + "---|" * len(magnitudes),
    ]
    for policy, points in entry["curves"].items():
        lines.append(f"| {policy} | " + " | ".join(_rate(p) for p in points) + " |")
    lines += ["", f"Paired runs over the speeds and seeds ({PAIRED_BASELINE} the baseline; per speed in "
              f"[per_speed.md](per_speed.md)):", "", paired_table(stats, disturbance)]
    lines += ["", "Settled speed RMSE of the runs that held (m/s):", "", f"| policy | {head} |",
              "|---|" + "---|" * len(magnitudes)]
    for policy, points in entry["curves"].items():
        lines.append(f"| {policy} | " + " | ".join(_rmse(p["settled_speed_rmse_held_m_per_s"]) for p in points) + " |")
    speeds = grid.speeds_m_per_s
    lines += ["", f"Largest {label} survived ({unit}; every seed held there and below), by target speed (m/s):", "",
              "| policy | " + " | ".join(f"{s:g}" for s in speeds) + " |", "|---|" + "---|" * len(speeds)]
    for policy, by_speed in entry["largest_survived"].items():
        lines.append(f"| {policy} | " + " | ".join(_show(disturbance, by_speed[f'{s:g}']) for s in speeds) + " |")
    lines += ["", "Falls by cause (all disturbed magnitudes): " + "; ".join(
        f"{policy} " + (", ".join(f"{cause} {n}" for cause, n in causes.items()) or "none")
        for policy, causes in entry["fall_causes"].items()) + "."]
    best = entry["best"]
    others = ", ".join(best["tied_on_falls"])
    tied = f"; tied on falls with {others}, ahead on tracking" if others else ""
    lines += ["", f"Copes best: **{best['policy']}** (mean fall rate {best['mean_fall_rate']:.0%} over the disturbed "
              f"magnitudes; settled RMSE of its held runs {_rmse(best['settled_speed_rmse_held_m_per_s'])} m/s"
              f"{tied}).", ""]
    return "\n".join(lines)


def glance_tables(stats: dict[str, Any], config: RobustnessFile) -> str:
    """Two tables: each disturbance's falls at every magnitude per policy, and the largest curb down / up
    each policy survived per speed (when curbs were swept)."""
    policies = config.robustness.row_policies
    lines = ["| disturbance (magnitudes) | " + " | ".join(policies) + " |", "|---|" + "---|" * len(policies)]
    for disturbance, entry in stats["disturbances"].items():
        label, unit, factor = display(disturbance)
        points = {policy: entry["curves"][policy][1:] for policy in policies}
        shown = " / ".join(f"{p['magnitude'] * factor:g}" for p in points[policies[0]])
        runs = points[policies[0]][0]["runs"]
        cells = [" / ".join(str(p["falls"]) for p in points[policy]) + f" of {runs}" for policy in policies]
        lines.append(f"| {label} {shown} {unit} | " + " | ".join(cells) + " |")
    curbs = stats["disturbances"]
    if "curb_down_m" in curbs and "curb_up_m" in curbs:
        speeds = config.robustness.speeds_m_per_s
        lines += ["", "Largest curb survived (cm, down / up; every height below it survived too), by target speed:",
                  "", "| policy | " + " | ".join(f"{s:g} m/s" for s in speeds) + " |", "|---|" + "---|" * len(speeds)]
        for policy in policies:
            cells = [f"{_show('curb_down_m', curbs['curb_down_m']['largest_survived'][policy][f'{s:g}'])} / "
                     f"{_show('curb_up_m', curbs['curb_up_m']['largest_survived'][policy][f'{s:g}'])}" for s in speeds]
            lines.append(f"| {policy} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def verdict_table(stats: dict[str, Any], config: RobustnessFile) -> str:
    """One line per disturbance: the mean fall rate of every policy over its disturbed magnitudes, the best marked."""
    policies = config.robustness.row_policies
    lines = ["| disturbance | " + " | ".join(policies) + " | copes best |", "|---|" + "---|" * (len(policies) + 1)]
    for disturbance, entry in stats["disturbances"].items():
        label, unit, factor = display(disturbance)
        top = max(p["magnitude"] for p in entry["curves"][policies[0]]) * factor
        rates = [float(np.mean([p["fall_rate"] for p in entry["curves"][policy][1:]])) for policy in policies]
        lines.append(f"| {label}, up to {top:g} {unit} | " + " | ".join(f"{r:.0%}" for r in rates)
                     + f" | {_best(entry['best'])} |")
    return "\n".join(lines)


def _json_ready(value: Any) -> Any:
    """``value`` with every NaN as None (``null``): strict JSON, which has no NaN."""
    if isinstance(value, dict):
        return {key: _json_ready(item) for key, item in value.items()}
    if isinstance(value, list | tuple):
        return [_json_ready(item) for item in value]
    if isinstance(value, float) and math.isnan(value):
        return None
    return value


def _best(best: dict[str, Any]) -> str:
    others = ", ".join(best["tied_on_falls"])
    return best["policy"] + (f" (tie on falls with {others})" if others else "")


def plot_fall_rates(stats: dict[str, Any], config: RobustnessFile, path: Path) -> None:
    """Fall rate against magnitude, one panel per disturbance, one line per policy with its Wilson interval."""
    entries = stats["disturbances"]
    columns = min(len(entries), 3)
    panel_rows = -(-len(entries) // columns)
    fig = Figure(figsize=(4.2 * columns, 3.4 * panel_rows + 0.4), layout="constrained")
    axes = list(fig.subplots(panel_rows, columns, squeeze=False).flat)
    for unused in axes[len(entries):]:
        unused.set_visible(False)
    axes = axes[:len(entries)]
    policies = config.robustness.row_policies
    for ax, (disturbance, entry) in zip(axes, entries.items(), strict=True):
        label, unit, factor = display(disturbance)
        magnitudes = np.array([p["magnitude"] for p in entry["curves"][policies[0]]]) * factor
        spread = 0.012 * (magnitudes.max() - magnitudes.min() or 1.0)
        for k, policy in enumerate(policies):
            points = entry["curves"][policy]
            rate = np.array([p["fall_rate"] for p in points])
            # Clipped at 0: at a rate of 0 or 1 the interval's end meets the rate to within rounding.
            low = np.maximum(rate - np.array([p["fall_rate_ci95"][0] for p in points]), 0.0)
            high = np.maximum(np.array([p["fall_rate_ci95"][1] for p in points]) - rate, 0.0)
            offset = (k - (len(policies) - 1) / 2) * spread  # side by side, so the intervals stay readable
            ax.errorbar(magnitudes + offset, rate, yerr=[low, high], marker="o", ms=4, capsize=2, label=policy)
        ax.set_xlabel(f"{label} ({unit})")
        ax.set_ylim(-0.03, 1.03)
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("fall rate (95 % Wilson interval)")
    axes[-1].legend(fontsize=8, loc="best")
    grid = config.robustness
    fig.suptitle(f"Fall rate over {len(grid.speeds_m_per_s)} speeds x {grid.seeds} seeds, {grid.hops} hops per run "
                 f"(curbs and stairs: {grid.scripted_seeds} seed(s), {grid.scripted_hops} hops)", fontsize=10)
    fig.savefig(path, dpi=110)


def write_robustness_report(outcome: RobustnessOutcome, config: RobustnessFile, *, force: bool, command: str) -> None:
    """Write the report into ``outcome.out_dir``, whole or not at all."""
    grid, rows = config.robustness, outcome.rows
    stats = summary(rows, config)
    with atomic_directory(outcome.out_dir, force=force) as staging:
        (staging / "robustness.csv").write_text(format_rows(rows, ROBUSTNESS_COLUMNS))
        plot_fall_rates(stats, config, staging / "fall_rate.png")
        meta = {
            "command": command, "config": str(config.path or "defaults"), "backend": outcome.backend,
            "cells": len(rows), "computed": outcome.computed, "reused": outcome.reused,
            "elapsed_s": outcome.elapsed_s, "wall_time_s": outcome.elapsed_s, "policies": list(grid.policies),
            "reference_policies": {name: {"policy": ref.policy, "env": dict(ref.env)}
                                   for name, ref in grid.reference_policies.items()},
            "mixes": {name: dict(mix) for name, mix in grid.mixes.items()},
            "paired_baseline": PAIRED_BASELINE,
            "paired_test": "exact two-sided McNemar, scipy.stats.binomtest(b, b + c, 0.5), p = 1 if b + c = 0",
            "speeds_m_per_s": list(grid.speeds_m_per_s), "seeds": list(grid.seed_values), "hops": grid.hops,
            "settle_hops": grid.settle_hops, "push_probability": grid.push_probability,
            "scripted_seeds": list(grid.scripted_seed_values),
            "scripted_hops": grid.scripted_hops, "scripted_step_hop": grid.scripted_step_hop,
            "interval": "Wilson score, 95 % (scipy.stats.binomtest(...).proportion_ci), over the runs of each point",
        }
        (staging / "summary.json").write_text(json.dumps(_json_ready({**meta, **stats}), indent=1, allow_nan=False)
                                              + "\n")
        cost = float(np.mean([float(r["wall_time_s"]) for r in rows])) if rows else math.nan
        body = (
            f"# Robustness benchmark\n\n"
            f"Made by `{command}` (config `{config.path or 'defaults'}`) on {outcome.backend}: {len(rows)} cells "
            f"({outcome.computed} run here, {outcome.reused} reused), wall time {outcome.elapsed_s:.0f} s; one cell "
            f"costs {cost:.2f} s on one core (mean).\n\n"
            f"Each run: one policy at a constant target speed ({', '.join(f'{s:g}' for s in grid.speeds_m_per_s)} m/s) "
            f"for {grid.hops} hops from `reset(seed)` (seeds {_seeds(grid.seed_values)}) under one disturbance "
            f"(`SlipHopperEnv` keywords, slip_env/disturbances.py); pushes with probability {grid.push_probability:g} "
            f"per hop. Curbs and stairs (the `ground_heights_m` reset option, unseen by the policy): "
            f"{grid.scripted_hops} hops, the floor moving under landing {grid.scripted_step_hop + 1}, seeds "
            f"{list(grid.scripted_seed_values)}. Magnitude 0 is the undisturbed "
            f"robot. Fall rates pool the speeds and seeds of a point, with "
            f"95 % Wilson score intervals; the settled speed RMSE skips the first {grid.settle_hops} hops and counts "
            f"only the runs that held. Every policy at a point runs the same seeds (paired runs). {_extras(config)}"
            f"Every row is in [robustness.csv](robustness.csv), every number in [summary.json](summary.json), the "
            f"paired tables per speed in [per_speed.md](per_speed.md).\n\n"
            f"![fall rates](fall_rate.png)\n\n"
            f"## Verdict (mean fall rate over the disturbed magnitudes)\n\n{verdict_table(stats, config)}\n\n"
            f"## Falls at each magnitude\n\n{glance_tables(stats, config)}\n\n"
            f"## Per disturbance\n\n"
            + "\n".join(disturbance_tables(stats, config, d) for d in stats["disturbances"])
        )
        (staging / "summary.md").write_text(body)
        (staging / "per_speed.md").write_text(per_speed_tables(stats, config))


def _seeds(seeds: range) -> str:
    """A seed range as the report shows it: the list when short, else ``first to last``."""
    return str(list(seeds)) if len(seeds) <= 8 else f"{seeds[0]} to {seeds[-1]} ({len(seeds)} seeds)"


def _extras(config: RobustnessFile) -> str:
    """The report's sentence on the reference policies and the mixes (empty when there are none)."""
    grid = config.robustness
    parts = [f"`{name}` is {ref.policy} with env keywords {dict(ref.env)}"
             for name, ref in grid.reference_policies.items()]
    parts += [f"mix `{name}` sets {dict(mix)} at once" for name, mix in grid.mixes.items()]
    return ("Besides: " + "; ".join(parts) + ". ") if parts else ""
