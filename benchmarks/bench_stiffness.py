"""Time per stiffness estimate: TMM (scalar and vectorised), HMM, TMM-implicit and one numerical solve.

Run: ``python benchmarks/bench_stiffness.py``. Prints medians over repeats, and each as a ratio to
one full numerical (Newton, ``K_time``) solve.
"""

from __future__ import annotations

import math
import statistics
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

# A script run puts benchmarks/ first on sys.path; import this checkout's packages, not an installed one.
sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from baselines.stance import numerical_stiffness  # noqa: E402
from baselines.stiffness import hmm_stiffness, tmm_implicit_stiffness, tmm_stiffness  # noqa: E402

MASS, LEG, ANGLE, SPEED, VY = 30.0, 0.6, math.radians(30.0), 10.0, -1.0
VECTOR_POINTS = 100_000
REPEATS = 7


def median_seconds(function: Callable[[], object], *, calls_per_repeat: int, repeats: int = REPEATS) -> float:
    """Median over ``repeats`` of the wall time per call, s."""
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        for _ in range(calls_per_repeat):
            function()
        times.append((time.perf_counter() - start) / calls_per_repeat)
    return statistics.median(times)


def main() -> None:
    rng = np.random.default_rng(0)
    angles = rng.uniform(math.radians(10), math.radians(35), VECTOR_POINTS)
    speeds = rng.uniform(1.0, 15.0, VECTOR_POINTS)
    vertical = rng.uniform(-2.0, 0.0, VECTOR_POINTS)
    timings = {
        "TMM (scalar call)": median_seconds(lambda: tmm_stiffness(MASS, LEG, ANGLE, SPEED, VY), calls_per_repeat=2000),
        f"TMM (vectorised, per element of {VECTOR_POINTS})": median_seconds(
            lambda: tmm_stiffness(MASS, LEG, angles, speeds, vertical), calls_per_repeat=1
        ) / VECTOR_POINTS,
        "HMM (scalar call)": median_seconds(lambda: hmm_stiffness(MASS, LEG, ANGLE, SPEED, VY), calls_per_repeat=2000),
        f"HMM (vectorised, per element of {VECTOR_POINTS})": median_seconds(
            lambda: hmm_stiffness(MASS, LEG, angles, speeds, vertical), calls_per_repeat=1
        ) / VECTOR_POINTS,
        "TMM-implicit (scalar call)": median_seconds(
            lambda: tmm_implicit_stiffness(MASS, LEG, ANGLE, SPEED, VY), calls_per_repeat=200
        ),
        "TMM-implicit (vectorised, per element of 2000)": median_seconds(
            lambda: tmm_implicit_stiffness(MASS, LEG, angles[:2000], speeds[:2000], vertical[:2000]),
            calls_per_repeat=1,
        ) / 2000,
        "numerical K_time (Newton from TMM, one solve)": median_seconds(
            lambda: numerical_stiffness(MASS, LEG, ANGLE, SPEED, VY), calls_per_repeat=5
        ),
    }
    numerical = timings["numerical K_time (Newton from TMM, one solve)"]
    width = max(len(name) for name in timings)
    print(f"median over {REPEATS} repeats; m={MASS} kg, L0={LEG} m, theta0=30 deg, u={SPEED} m/s, vy0={VY} m/s")
    print(f"{'estimate':<{width}}  {'time per estimate':>18}  {'ratio to numerical':>18}")
    for name, seconds in timings.items():
        print(f"{name:<{width}}  {seconds * 1e6:>15.3f} us  {seconds / numerical:>18.2e}")


if __name__ == "__main__":
    main()
