"""What one grid cell measured (an episode's fall, tracking and loads), as the columns a grid job's row holds.

Shared by the sweep (:mod:`evaluation.sweep`) and the robustness benchmark (:mod:`evaluation.robustness`):
one definition of a fall, hops survived and the settled speed RMSE, so their rows mean the same.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

#: What a cell measured. ``fell`` 0/1; ``termination`` the env's name for the fall ("" if none);
#: ``hops_survived`` the hops finished before the falling one (= ``hops`` if it never fell); speed RMSEs
#: (m/s) against the target over every measured hop and over those after ``settle_hops``;
#: ``stance_time_error`` the mean ``|Ts - Ts_desired| / Ts_desired``; ``sweep_angle_mean_rad`` the mean
#: touchdown + liftoff angle; ``sweep_utilisation`` the mean sweep over ``2 theta_max``;
#: ``peak_grf_median_bw`` the median hop's peak vertical ground reaction force in body weights and
#: ``cost_of_transport`` the mean mechanical cost of transport (:func:`evaluation.shared.metrics.load_metrics`);
#: ``wall_time_s`` the cell's wall time (env, policy and episode).
RESULT_COLUMNS: tuple[str, ...] = (
    "hops",
    "fell",
    "termination",
    "hops_survived",
    "speed_rmse_m_per_s",
    "speed_rmse_settled_m_per_s",
    "stance_time_error",
    "sweep_angle_mean_rad",
    "sweep_utilisation",
    "peak_grf_median_bw",
    "cost_of_transport",
    "wall_time_s",
)


def cell_metrics(columns: dict[str, np.ndarray], termination: str | None, settle_hops: int) -> dict[str, Any]:
    """The measured columns of :data:`RESULT_COLUMNS` (no ``hops``, no wall time) from one episode's log."""
    from evaluation.shared.metrics import MetricSettings, episode_metrics

    fell = termination is not None
    metrics = episode_metrics(columns, fell, MetricSettings(settle_hops=settle_hops))
    measured = np.isfinite(columns["forward_speed"]) & np.isfinite(columns["stance_time"])
    sweep = columns["sweep_angle"][measured]
    return {
        "fell": int(fell),
        "termination": termination or "",
        "hops_survived": int(columns["hop"].size) - int(fell),
        "speed_rmse_m_per_s": metrics["speed_rmse"],
        "speed_rmse_settled_m_per_s": metrics["speed_rmse_settled"],
        "stance_time_error": metrics["stance_time_error"],
        "sweep_angle_mean_rad": float(np.mean(sweep)) if sweep.size else math.nan,
        "sweep_utilisation": metrics["sweep_utilisation"],
        "peak_grf_median_bw": metrics["peak_grf_median"],
        "cost_of_transport": metrics["cost_of_transport"],
    }


def csv_text(value: Any) -> str:
    """One value as a row's CSV text: strings as they are, ints and bools as integers, floats as ``repr``."""
    if isinstance(value, str):
        return value
    if isinstance(value, (bool, int, np.integer)):
        return str(int(value))
    return repr(float(value))
