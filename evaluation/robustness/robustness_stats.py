"""The robustness benchmark's statistics: fall rates with Wilson intervals, McNemar's test of each policy
against :data:`~evaluation.robustness.robustness_config.PAIRED_BASELINE` on the paired runs, hops to the
fall, settled tracking, largest magnitude held.

Pure functions of the rows (:data:`evaluation.robustness.robustness_cells.ROBUSTNESS_COLUMNS`), so the
markdown, the JSON and the figure all report the same numbers. The intervals and tests are SciPy's
(:func:`scipy.stats.binomtest`), from :mod:`evaluation.shared.fall_statistics`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from evaluation.robustness.robustness_config import PAIRED_BASELINE, UNDISTURBED, RobustnessFile
from evaluation.shared.fall_statistics import (
    CONFIDENCE_LEVEL,
    fall_rate_stats,
    fell,
    mcnemar_exact,
    paired_mcnemar_test,
    wilson_interval,
)
from evaluation.shared.journal import Row

__all__ = ["CONFIDENCE_LEVEL", "mcnemar_exact", "wilson_interval"]

def _pair_key(row: Row) -> tuple[str, float, float, int]:
    return row["disturbance"], float(row["magnitude"]), float(row["speed_m_per_s"]), int(row["seed"])


def paired_test(rows: Sequence[Row], baseline_rows: Sequence[Row]) -> dict[str, Any]:
    """McNemar's test of ``rows`` (one policy's runs) against ``baseline_rows`` on the runs they share.

    Runs pair on (disturbance, magnitude, speed, seed): the same seeded disturbance sequence. Returns
    ``pairs`` (matched runs), ``b`` (policy fell, baseline held), ``c`` (baseline fell, policy held) and
    ``p`` (:func:`mcnemar_exact`; NaN without pairs).
    """
    return paired_mcnemar_test(rows, baseline_rows, _pair_key)


def hops_to_fall(rows: Sequence[Row]) -> dict[str, Any]:
    """Of the runs that fell: ``falls`` (their count) and ``median_hop`` (the median index of the falling
    hop, counted from 0: the hops finished before it; NaN without falls)."""
    hops = [int(r["hops_survived"]) for r in rows if fell(r)]
    return {"falls": len(hops), "median_hop": float(np.median(hops)) if hops else math.nan}


def _rows_at(rows: Sequence[Row], policy: str, disturbance: str, magnitude: float, speed: float | None = None):
    """The rows of one curve point: the undisturbed rows stand for magnitude 0 of every disturbance."""
    name = UNDISTURBED if magnitude == 0.0 else disturbance
    return [
        r for r in rows
        if r["policy"] == policy and r["disturbance"] == name and math.isclose(float(r["magnitude"]), magnitude)
        and (speed is None or math.isclose(float(r["speed_m_per_s"]), speed))
    ]


def point_stats(rows: Sequence[Row]) -> dict[str, Any]:
    """Runs, falls, fall rate with its Wilson interval, and the mean settled speed RMSE of the runs that held."""
    return fall_rate_stats(rows)


def curve(rows: Sequence[Row], config: RobustnessFile, policy: str, disturbance: str,
          speed: float | None = None) -> list[dict[str, Any]]:
    """One policy's points of one disturbance (magnitude 0 first), pooled over speeds unless ``speed`` is given."""
    return [{"magnitude": m, **point_stats(_rows_at(rows, policy, disturbance, m, speed))}
            for m in _magnitudes(config, disturbance)]


def _magnitudes(config: RobustnessFile, disturbance: str) -> tuple[float, ...]:
    """A family's magnitudes as its curve gives them: 0 (the undisturbed runs) first, then the swept ones."""
    return (0.0, *dict(config.robustness.families())[disturbance])


def paired_points(rows: Sequence[Row], config: RobustnessFile, policy: str, disturbance: str,
                  speed: float | None = None) -> list[dict[str, Any]]:
    """One policy's points of one disturbance (as :func:`curve`) with ``mcnemar`` (:func:`paired_test`
    against :data:`PAIRED_BASELINE`'s runs; None when the baseline is not run) and ``hops_to_fall``."""
    points = []
    baseline_run = PAIRED_BASELINE in config.robustness.row_policies
    for magnitude in _magnitudes(config, disturbance):
        mine = _rows_at(rows, policy, disturbance, magnitude, speed)
        test = None
        if baseline_run:
            test = paired_test(mine, _rows_at(rows, PAIRED_BASELINE, disturbance, magnitude, speed))
        points.append({"magnitude": magnitude, **point_stats(mine), "mcnemar": test,
                       "hops_to_fall": hops_to_fall(mine)})
    return points


def largest_survived(rows: Sequence[Row], config: RobustnessFile, policy: str, disturbance: str,
                     speed: float) -> float | None:
    """The largest magnitude at which every seed held at ``speed``, and at every smaller magnitude too.

    None: the policy fell at that speed even undisturbed.
    """
    best = None
    for point in curve(rows, config, policy, disturbance, speed):
        if point["runs"] == 0 or point["falls"] > 0:
            break
        best = point["magnitude"]
    return best


def best_policy(rows: Sequence[Row], config: RobustnessFile, disturbance: str) -> dict[str, Any]:
    """The policy that copes best with ``disturbance``: lowest mean fall rate over its disturbed magnitudes
    (pooled over speeds), ties broken by the lower mean settled RMSE of the held runs.

    Returns ``policy``, ``mean_fall_rate``, ``settled_speed_rmse_held_m_per_s`` and ``tied_on_falls`` (the
    other policies with the same mean fall rate: the verdict then rests on tracking alone).
    """
    scored = []
    for policy in config.robustness.row_policies:
        points = curve(rows, config, policy, disturbance)[1:]
        rate = float(np.mean([p["fall_rate"] for p in points]))
        rmse = [p["settled_speed_rmse_held_m_per_s"] for p in points]
        rmse = [v for v in rmse if math.isfinite(v)]
        scored.append((rate, float(np.mean(rmse)) if rmse else math.inf, policy))
    rate, rmse, policy = min(scored)
    tied = [p for r, _, p in scored if math.isclose(r, rate, abs_tol=1e-12) and p != policy]
    return {"policy": policy, "mean_fall_rate": rate, "settled_speed_rmse_held_m_per_s": rmse, "tied_on_falls": tied}


def summary(rows: Sequence[Row], config: RobustnessFile) -> dict[str, Any]:
    """Everything the report states, as one JSON-ready mapping (NaN where nothing was measured)."""
    grid = config.robustness
    policies = grid.row_policies
    disturbances = {}
    for disturbance, _ in grid.families():
        disturbances[disturbance] = {
            "curves": {p: paired_points(rows, config, p, disturbance) for p in policies},
            "curves_by_speed": {
                p: {f"{s:g}": paired_points(rows, config, p, disturbance, s) for s in grid.speeds_m_per_s}
                for p in policies
            },
            "largest_survived": {
                p: {f"{s:g}": largest_survived(rows, config, p, disturbance, s) for s in grid.speeds_m_per_s}
                for p in policies
            },
            "best": best_policy(rows, config, disturbance),
        }
        disturbances[disturbance]["fall_causes"] = {p: fall_causes(rows, p, disturbance) for p in policies}
    return {"disturbances": disturbances}


def fall_causes(rows: Sequence[Row], policy: str, disturbance: str) -> dict[str, int]:
    """How often each termination ended ``policy``'s runs under ``disturbance`` (its disturbed magnitudes)."""
    causes: dict[str, int] = {}
    for r in rows:
        if r["policy"] == policy and r["disturbance"] == disturbance and r["fell"] == "1":
            causes[r["termination"]] = causes.get(r["termination"], 0) + 1
    return dict(sorted(causes.items()))
