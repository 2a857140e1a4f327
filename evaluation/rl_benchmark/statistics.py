"""The benchmark's statistics, all from ``rliable`` (Agarwal et al., NeurIPS 2021): the interquartile mean
(IQM) with stratified-bootstrap confidence intervals and the probability of improvement.

Score matrices are ``(runs, tasks)``: a run is one training seed, a task one test seed of a profile.
The stratified bootstrap resamples the runs within each task (:func:`rliable.library.get_interval_estimates`,
percentile intervals); every interval here is drawn with ``reps`` samples seeded by the caller, so a
report is reproducible. rliable 1.2's stratified bootstraps draw their indices from NumPy's global
random state (``np.random.choice``), not from the ``random_state`` they are given, so each call here
seeds the global state for its draws and puts the caller's state back afterwards. Why rliable: the
field's reference implementation, not re-derived here.
"""

from __future__ import annotations

import contextlib
import warnings
from collections.abc import Callable, Iterator

import numpy as np

#: How the report names the method (with the number of samples).
METHOD = "rliable stratified bootstrap (get_interval_estimates, percentile intervals)"


def _rliable():
    try:
        from rliable import library, metrics
    except ImportError as exc:
        raise ValueError(
            "slip-bench rl-benchmark needs rliable: pip install -c constraints-cpu.txt -e '.[rl]'"
        ) from exc
    return library, metrics


@contextlib.contextmanager
def _seeded(seed: int) -> Iterator[np.random.RandomState]:
    """NumPy's global random state seeded with ``seed`` inside the block (restored after), and a RandomState
    of the same seed for rliable's ``random_state``; arch's deprecation warning about the latter silenced."""
    saved = np.random.get_state()
    np.random.seed(seed)
    try:
        with warnings.catch_warnings():
            warnings.filterwarnings("ignore", message="random_state is deprecated", category=FutureWarning)
            yield np.random.RandomState(seed)
    finally:
        np.random.set_state(saved)


def _interval(scores: np.ndarray, func: Callable[[np.ndarray], np.ndarray], reps: int, seed: int,
              confidence: float = 0.95) -> tuple[np.ndarray, np.ndarray]:
    library, _ = _rliable()
    with _seeded(seed) as random_state:
        point, interval = library.get_interval_estimates(
            {"x": scores}, func, reps=reps, confidence_interval_size=confidence, random_state=random_state)
    return np.asarray(point["x"], float), np.asarray(interval["x"], float)


def iqm_with_ci(scores: np.ndarray, reps: int, seed: int) -> dict[str, float]:
    """IQM of a ``(runs, tasks)`` matrix with its 95 % stratified-bootstrap CI: ``{"iqm", "ci_low", "ci_high"}``."""
    _, metrics = _rliable()
    scores = np.asarray(scores, dtype=float)
    point, interval = _interval(scores, lambda x: np.array([metrics.aggregate_iqm(x)]), reps, seed)
    return {"iqm": float(point[0]), "ci_low": float(interval[0, 0]), "ci_high": float(interval[1, 0])}


def probability_of_improvement(lower_is_better_x: np.ndarray, lower_is_better_y: np.ndarray, reps: int,
                               seed: int) -> dict[str, float]:
    """P(a run of X scores lower than a run of Y), averaged over tasks (rliable's, on the negated scores), with
    its 95 % stratified-bootstrap CI: ``{"probability", "ci_low", "ci_high"}``."""
    library, metrics = _rliable()
    x, y = -np.asarray(lower_is_better_x, float), -np.asarray(lower_is_better_y, float)
    with _seeded(seed) as random_state:
        point, interval = library.get_interval_estimates(
            {"x,y": (x, y)}, lambda a, b: np.array([metrics.probability_of_improvement(a, b)]), reps=reps,
            random_state=random_state)
    return {"probability": float(point["x,y"][0]), "ci_low": float(interval["x,y"][0, 0]),
            "ci_high": float(interval["x,y"][1, 0])}


def iqm_curve_with_ci(curves: np.ndarray, reps: int, seed: int) -> dict[str, list[float]]:
    """IQM over runs at each point of ``(runs, points)`` curves, with 95 % CI bands (runs resampled whole)."""
    _, metrics = _rliable()
    scores = np.asarray(curves, dtype=float)[:, None, :]  # one task: a run's curve is resampled as a whole
    point, interval = _interval(
        scores, lambda x: np.array([metrics.aggregate_iqm(x[..., j]) for j in range(x.shape[-1])]), reps, seed)
    return {"iqm": point.tolist(), "ci_low": interval[0].tolist(), "ci_high": interval[1].tolist()}
