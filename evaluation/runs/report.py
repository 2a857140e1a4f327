"""Evaluation report: policy x metric table (markdown), ``metrics.json``, per-hop CSVs and plots.

``metrics.json`` maps policy name -> metric name -> ``{"mean": .., "std": ..}`` over seeds, with the
metric names of :data:`evaluation.shared.metrics.METRIC_NAMES`. Units: speeds and speed errors m/s, angles
rad, ``sweep_utilisation`` and ``stance_time_error`` dimensionless, ``contact_dropouts`` physics steps
and ``action_clipped_hops`` hops per run (each with a ``total`` over the seeds), ``falls`` the fall
rate per run (its ``total`` is the count).
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from pathlib import Path

from evaluation.runs.plots import write_plots
from evaluation.runs.run_cache import write_run_csv
from evaluation.runs.run_spec import RunLog
from evaluation.shared.metrics import (
    LOAD_METRIC_NAMES,
    TRACKING_METRIC_NAMES,
    MetricSettings,
    aggregate,
    episode_metrics,
)
from slip_common.atomic_io import atomic_directory

#: How each metric is shown in the markdown table: (column header, scale, decimals).
TABLE_FORMAT: dict[str, tuple[str, float, int]] = {
    "speed_rmse": ("speed RMSE (m/s)", 1.0, 3),
    "speed_rmse_settled": ("settled RMSE (m/s)", 1.0, 3),
    "steady_state_error": ("steady-state err (m/s)", 1.0, 3),
    "overshoot": ("overshoot (m/s)", 1.0, 3),
    "speed_alternation": ("speed alternation (m/s)", 1.0, 3),
    "top_speed": ("top speed (m/s)", 1.0, 1),
    "sweep_utilisation": ("sweep use", 1.0, 3),
    "asymmetry": ("asymmetry (deg)", 180.0 / math.pi, 2),
    "stance_time_error": ("stance-time err (%)", 100.0, 1),
    "touchdown_angle_error": ("landed-angle err, median (deg)", 180.0 / math.pi, 2),
    "touchdown_angle_error_max": ("landed-angle err, max (deg)", 180.0 / math.pi, 2),
    "contact_dropouts": ("contact dropouts (steps)", 1.0, 1),
    "action_clipped_hops": ("clipped actions (hops)", 1.0, 1),
    "falls": ("falls", 1.0, 2),
    "peak_grf_median": ("peak GRF, median (BW)", 1.0, 2),
    "peak_grf_max": ("peak GRF, max (BW)", 1.0, 2),
    "mean_grf_median": ("stance-mean GRF, median (BW)", 1.0, 2),
    "touchdown_impact_median": ("landing impact, median (BW)", 1.0, 2),
    "cost_of_transport": ("cost of transport", 1.0, 3),
    "positive_work": ("positive work (J/hop)", 1.0, 1),
}


def compute_metrics(
    logs: list[RunLog], settings: MetricSettings | None = None
) -> dict[str, dict[str, dict[str, float]]]:
    """policy -> metric -> {"mean", "std"} over the seeds of each policy, in first-seen policy order."""
    per_policy: dict[str, list[dict[str, float]]] = {}
    for log in logs:
        per_policy.setdefault(log.spec.policy, []).append(episode_metrics(log.columns, log.fell, settings))
    return {policy: aggregate(values) for policy, values in per_policy.items()}


def metrics_table(metrics: dict[str, dict[str, dict[str, float]]],
                  names: tuple[str, ...] = TRACKING_METRIC_NAMES) -> str:
    """Markdown table, one row per policy, ``mean ± std`` per metric of ``names`` (the tracking metrics)."""
    header = "| policy | " + " | ".join(TABLE_FORMAT[m][0] for m in names) + " |"
    rule = "|---|" + "---|" * len(names)
    rows = [header, rule]
    for policy, values in metrics.items():
        cells = []
        for name in names:
            _, scale, decimals = TABLE_FORMAT[name]
            mean, std = values[name]["mean"] * scale, values[name]["std"] * scale
            cells.append("n/a" if math.isnan(mean) else f"{mean:.{decimals}f} ± {std:.{decimals}f}")
        rows.append(f"| {policy} | " + " | ".join(cells) + " |")
    return "\n".join(rows)


def write_report(
    logs: list[RunLog],
    out_dir: Path,
    *,
    title: str,
    settings: MetricSettings | None = None,
    notes: str = "",
    plot: Callable[[list[RunLog], Path], list[Path]] = write_plots,
    force: bool = False,
) -> dict[str, dict[str, dict[str, float]]]:
    """Write ``report.md``, ``metrics.json``, ``logs/*.csv`` and the plots into ``out_dir``, whole or not at all.

    ``out_dir`` must be new or empty, or (with ``force``) a previous slip-bench report; anything else
    raises :class:`slip_common.atomic_io.OutputError` untouched (see :func:`slip_common.atomic_io.atomic_directory`).
    """
    metrics = compute_metrics(logs, settings)
    with atomic_directory(out_dir, force=force) as staging:
        (staging / "logs").mkdir()
        for log in logs:
            write_run_csv(log, staging / "logs" / f"{log.spec.key}.csv")
        plots = plot(logs, staging)
        (staging / "metrics.json").write_text(json.dumps(metrics, indent=2, allow_nan=True) + "\n")
        runs = "\n".join(
            f"- `{log.spec.key}`: {log.hops} hops, " + (f"fell ({log.termination})" if log.fell else "completed")
            for log in logs
        )
        figures = "\n".join(f"![{p.stem}]({p.name})" for p in plots)
        body = (
            f"# {title}\n\n{notes}\n\n## Metrics (mean ± std over seeds)\n\n{metrics_table(metrics)}\n\n"
            f"## Loads and energy (mean ± std over seeds)\n\n{metrics_table(metrics, LOAD_METRIC_NAMES)}\n\n"
            f"Definitions: `evaluation/shared/metrics.py`. Machine-readable: [metrics.json](metrics.json).\n\n"
            f"## Runs\n\n{runs}\n\n## Figures\n\n{figures}\n"
        )
        (staging / "report.md").write_text(body)
    return metrics
