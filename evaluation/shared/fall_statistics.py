"""Fall statistics of paired runs: the Wilson interval of a fall rate and McNemar's exact test.

Why here: the robustness benchmark (:mod:`evaluation.robustness`) and the robust track of the RL benchmark
(:mod:`evaluation.rl_benchmark.robust_track`) report falls alike, and a job imports no other job. The
intervals and tests are SciPy's (:func:`scipy.stats.binomtest`): one audited implementation, not a
hand-written formula.
"""

from __future__ import annotations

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
