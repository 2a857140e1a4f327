"""Fall statistics of paired runs: the Wilson interval of a fall rate and McNemar's exact test, and the fall
rate and the paired test of a set of grid cells' rows (:data:`evaluation.shared.cell_outcome.RESULT_COLUMNS`).

Why here: the robustness benchmark (:mod:`evaluation.robustness`) and the robust track of the RL benchmark
(:mod:`evaluation.rl_benchmark.robust_track`) report falls alike, and a job imports no other job. The
intervals and tests are SciPy's (:func:`scipy.stats.binomtest`): one audited implementation, not a
hand-written formula.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Hashable, Mapping, Sequence
from typing import Any

import numpy as np
from scipy.stats import binomtest

#: The confidence level of every interval the reports give.
CONFIDENCE_LEVEL = 0.95


def wilson_interval(falls: int, runs: int, confidence_level: float = CONFIDENCE_LEVEL) -> tuple[float, float]:
    """The Wilson score interval (95 % by default) of a fall rate ``falls / runs``; (0, 1) without runs.

    SciPy's ``binomtest(falls, runs).proportion_ci(method="wilson")``, its ends clipped to hold the rate
    (at 0 or n falls the end is the rate itself, not its rounding). Why Wilson: unlike the normal (Wald)
    interval it stays inside [0, 1] and is not empty at 0 or n falls, the usual outcome of a few seeds.
    Raises ValueError naming ``falls`` or ``runs`` unless ``0 <= falls <= runs``.
    """
    if runs < 0 or not 0 <= falls <= max(runs, 0):
        raise ValueError(f"wilson_interval: need 0 <= falls <= runs, got falls={falls}, runs={runs}")
    if runs == 0:
        return 0.0, 1.0
    ci = binomtest(falls, runs).proportion_ci(confidence_level=confidence_level, method="wilson")
    p = falls / runs
    return min(max(0.0, float(ci.low)), p), max(min(1.0, float(ci.high)), p)


def mcnemar_exact(b: int, c: int) -> float:
    """The exact two-sided McNemar p-value of ``b`` and ``c`` discordant pairs: ``binomtest(b, b + c, 0.5)``.

    ``b``: pairs where the policy fell and the baseline held; ``c``: the reverse. 1.0 without discordant
    pairs (nothing tells them apart). Why exact: a few seeds give few discordant pairs, where the
    chi-square approximation is poor. Raises ValueError naming ``b`` or ``c`` if negative.
    """
    if b < 0 or c < 0:
        raise ValueError(f"mcnemar_exact: b and c must be >= 0, got b={b}, c={c}")
    if b + c == 0:
        return 1.0
    return float(binomtest(b, b + c, 0.5).pvalue)


def fell(row: Mapping[str, str]) -> bool:
    """Whether the run of a grid cell's row fell (its ``fell`` column is ``"1"``)."""
    return row["fell"] == "1"


def fall_rate_stats(rows: Sequence[Mapping[str, str]], **entries: Any) -> dict[str, Any]:
    """Of some runs' rows: ``runs``, ``falls``, the ``fall_rate`` (NaN without runs) and its Wilson interval
    ``fall_rate_ci95``, then ``entries`` (a job's own numbers, in this place of its report's order), then the
    mean settled speed RMSE of the runs that held, ``settled_speed_rmse_held_m_per_s`` (over its finite values,
    NaN without one), and ``held``, how many finite values that mean is of."""
    falls = sum(fell(r) for r in rows)
    low, high = wilson_interval(falls, len(rows))
    held = [float(r["speed_rmse_settled_m_per_s"]) for r in rows if not fell(r)]
    held = [v for v in held if math.isfinite(v)]
    return {
        "runs": len(rows),
        "falls": falls,
        "fall_rate": falls / len(rows) if rows else math.nan,
        "fall_rate_ci95": [low, high],
        **entries,
        "settled_speed_rmse_held_m_per_s": float(np.mean(held)) if held else math.nan,
        "held": len(held),
    }


def paired_mcnemar_test(rows: Sequence[Mapping[str, str]], baseline_rows: Sequence[Mapping[str, str]],
                        key: Callable[[Mapping[str, str]], Hashable]) -> dict[str, Any]:
    """McNemar's exact test of ``rows`` (one policy's runs) against ``baseline_rows`` on the runs they share: two
    runs pair when their ``key`` (what fixes the seeded disturbance sequence) is the same. ``pairs`` (matched
    runs), ``b`` (the policy fell, the baseline held), ``c`` (the reverse) and ``p`` (:func:`mcnemar_exact`; NaN
    without pairs)."""
    baseline = {key(r): fell(r) for r in baseline_rows}
    pairs = b = c = 0
    for row in rows:
        other = baseline.get(key(row))
        if other is None:
            continue
        pairs += 1
        b += fell(row) and not other
        c += other and not fell(row)
    return {"pairs": pairs, "b": b, "c": c, "p": mcnemar_exact(b, c) if pairs else math.nan}
