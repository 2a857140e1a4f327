"""The benchmark's figures: validation learning curves with CI bands and TMM's line; ratio IQMs with CIs."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

from matplotlib.figure import Figure
from matplotlib.ticker import FuncFormatter

from slip_common.atomic_io import atomic_file


def learning_curve_data(summary: dict[str, Any]) -> dict[str, Any]:
    """The part of a benchmark summary that :func:`plot_learning_curves` reads, in the summary's own layout.

    Why: the docs store only this (a few numbers a learner) and draw the page's figure from it with the
    same function the benchmark draws ``learning_curves.png`` with.
    """
    learners = {name: {"runs": entry["runs"], "learning_curve": entry["learning_curve"]}
                for name, entry in summary["learners"].items() if entry.get("learning_curve")}
    return {"learners": learners,
            "tmm": {"validation_speed_rmse_m_per_s": summary["tmm"]["validation_speed_rmse_m_per_s"]}}


def _two_and_five(value: float, _: int) -> str:
    """A log axis's minor label at 2 and 5 x a power of ten only: every minor label crowds a short decade."""
    return f"{value:g}" if value > 0 and round(value / 10 ** math.floor(math.log10(value))) in (2, 5) else ""


def plot_learning_curves(summary: dict[str, Any], path: str | Path) -> Figure:
    """Write ``path`` (PNG, by one rename: a crash leaves it as it was) and return its figure: validation speed
    RMSE (m/s) against training hops, each learner's IQM over runs as a line with its 95 % CI shaded, TMM dashed.

    ``summary`` is a benchmark summary or its :func:`learning_curve_data`; learners without a curve are left out.
    """
    fig = Figure(figsize=(7, 4))
    ax = fig.subplots()
    for learner, entry in summary["learners"].items():
        curve = entry.get("learning_curve")
        if not curve:
            continue
        line = ax.plot(curve["timesteps"], curve["iqm"], marker=".", label=f"{learner} (IQM, {entry['runs']} runs)")
        ax.fill_between(curve["timesteps"], curve["ci_low"], curve["ci_high"], color=line[0].get_color(), alpha=0.2)
    ax.axhline(summary["tmm"]["validation_speed_rmse_m_per_s"], color="k", ls="--", label="TMM")
    ax.set_yscale("log")  # a learner that falls is tens of times TMM's error: both must stay readable
    ax.yaxis.set_major_formatter(FuncFormatter(lambda value, _: f"{value:g}"))  # 0.5, not 5 x 10^-1
    ax.yaxis.set_minor_formatter(FuncFormatter(_two_and_five))
    ax.set_xlabel("training hops")
    ax.set_ylabel("validation speed RMSE (m/s, log)")
    ax.set_title("Learning curves on the validation profile (95 % CI bands)", fontsize=10)
    ax.legend(fontsize=8)
    fig.tight_layout()
    with atomic_file(path) as partial:
        fig.savefig(partial, dpi=110, format="png")
    return fig


def plot_ratios(summary: dict[str, Any], profiles: list[str], path: Path) -> None:
    """Speed-RMSE ratio to TMM per learner and profile: IQM with its 95 % CI (below 1: better than TMM)."""
    fig = Figure(figsize=(7, 1.2 + 0.9 * len(profiles)))
    axes = fig.subplots(len(profiles), 1, sharex=True, squeeze=False)[:, 0]
    learners = [name for name, entry in summary["learners"].items() if entry.get("runs")]
    for ax, profile in zip(axes, profiles, strict=True):
        for row, learner in enumerate(learners):
            ratio = summary["learners"][learner]["profiles"][profile]["ratio_to_tmm"]
            ax.errorbar(ratio["iqm"], row, xerr=[[ratio["iqm"] - ratio["ci_low"]], [ratio["ci_high"] - ratio["iqm"]]],
                        fmt="o", capsize=3)
        ax.axvline(1.0, color="k", ls="--", lw=1)
        ax.set_xscale("log")
        ax.set_yticks(range(len(learners)), learners, fontsize=8)
        ax.set_ylim(-0.7, len(learners) - 0.3)
        ax.set_title(profile, fontsize=9)
    axes[-1].set_xlabel("speed RMSE / TMM's (IQM, 95 % CI; 1 = TMM; log)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
