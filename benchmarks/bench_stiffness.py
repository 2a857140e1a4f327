"""Time per stiffness estimate and the tabulated estimator's accuracy.

Run: ``python benchmarks/bench_stiffness.py``. Prints, as medians over repeats: every closed form (TMM,
HMM, TMM-implicit) and the table, scalar and vectorised, and both exact paths (compiled, scipy), each as
a ratio to one scipy solve measured in the same run; the JIT first-call cost (a fresh numba cache in a
subprocess) and the cached-load cost; the compiled vs scipy agreement; and the table's max / p99 / median
error and feasibility agreement against the compiled solver on seeded random points, for both criteria.
"""

from __future__ import annotations

import math
import os
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

# A script run puts benchmarks/ first on sys.path; import this checkout's packages, not an installed one.
ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from slip_model.stance import numerical_stiffness  # noqa: E402
from slip_model.stance_batch import numerical_stiffness_batch  # noqa: E402
from slip_model.stiffness import hmm_stiffness, tmm_implicit_stiffness, tmm_stiffness  # noqa: E402
from slip_model.table import DOMAIN, table_stiffness  # noqa: E402

MASS, LEG, ANGLE, SPEED, VY = 30.0, 0.6, math.radians(30.0), 10.0, -1.0
VECTOR_POINTS = 100_000
BATCH_POINTS = 2000
ERROR_POINTS = 20_000
REPEATS = 7

_FIRST_CALL = """
import math, time
t0 = time.perf_counter()
from slip_model.stance import numerical_stiffness
from slip_model.stance_batch import numerical_stiffness_batch
from slip_model.stiffness import tmm_implicit_stiffness
from slip_model.table import table_stiffness
t1 = time.perf_counter()
numerical_stiffness(30.0, 0.6, math.radians(30.0), 10.0, -1.0)
numerical_stiffness_batch(30.0, 0.6, math.radians(30.0), 10.0, -1.0)
tmm_implicit_stiffness(30.0, 0.6, math.radians(30.0), 10.0, -1.0)
table_stiffness(30.0, 0.6, math.radians(30.0), 10.0, -1.0)
t2 = time.perf_counter()
print(t1 - t0, t2 - t1)
"""


def median_seconds(function: Callable[[], object], *, calls_per_repeat: int, repeats: int = REPEATS) -> float:
    """Median over ``repeats`` of the wall time per call, s."""
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        for _ in range(calls_per_repeat):
            function()
        times.append((time.perf_counter() - start) / calls_per_repeat)
    return statistics.median(times)


def first_call_seconds(cache_dir: str) -> tuple[float, float]:
    """(import s, first calls s) in a fresh interpreter whose numba cache lives in ``cache_dir``."""
    env = {**os.environ, "NUMBA_CACHE_DIR": cache_dir, "PYTHONPATH": str(ROOT)}
    output = subprocess.run([sys.executable, "-c", _FIRST_CALL], env=env, capture_output=True, text=True,
                            check=True, cwd=ROOT).stdout
    imports, calls = (float(v) for v in output.split())
    return imports, calls


def domain_sample(count: int, seed: int) -> tuple[np.ndarray, ...]:
    """Seeded uniform touchdowns over the table's declared domain; g drawn from Earth, Mars and Moon."""
    rng = np.random.default_rng(seed)

    def uniform(key: str) -> np.ndarray:
        return rng.uniform(*DOMAIN[key], count)

    return (uniform("mass_kg"), uniform("leg_length_m"), np.radians(uniform("touchdown_angle_deg")),
            uniform("forward_speed_m_per_s"), uniform("vertical_speed_m_per_s"),
            rng.choice([9.81, 3.71, 1.62], count))


def main() -> None:
    with tempfile.TemporaryDirectory() as cache:
        cold_import, cold_calls = first_call_seconds(cache)
        warm_import, warm_calls = first_call_seconds(cache)

    m, L0, angles, speeds, vertical, gravity = domain_sample(VECTOR_POINTS, seed=0)
    scalar = (MASS, LEG, ANGLE, SPEED, VY)
    table_stiffness(*scalar)  # load the table once: its load is not a per-call cost
    timings = {
        "TMM (scalar call)": median_seconds(lambda: tmm_stiffness(*scalar), calls_per_repeat=5000),
        f"TMM (vectorised, per element of {VECTOR_POINTS})": median_seconds(
            lambda: tmm_stiffness(m, L0, angles, speeds, vertical, gravity=gravity), calls_per_repeat=1
        ) / VECTOR_POINTS,
        "HMM (scalar call)": median_seconds(lambda: hmm_stiffness(*scalar), calls_per_repeat=5000),
        f"HMM (vectorised, per element of {VECTOR_POINTS})": median_seconds(
            lambda: hmm_stiffness(m, L0, angles, speeds, vertical, gravity=gravity), calls_per_repeat=1
        ) / VECTOR_POINTS,
        "TMM-implicit (scalar call)": median_seconds(lambda: tmm_implicit_stiffness(*scalar), calls_per_repeat=2000),
        f"TMM-implicit (vectorised, per element of {VECTOR_POINTS // 10})": median_seconds(
            lambda: tmm_implicit_stiffness(*(a[: VECTOR_POINTS // 10] for a in (m, L0, angles, speeds, vertical)),
                                           gravity=gravity[: VECTOR_POINTS // 10]),
            calls_per_repeat=1,
        ) / (VECTOR_POINTS // 10),
        "table K_time (scalar call)": median_seconds(lambda: table_stiffness(*scalar), calls_per_repeat=2000),
        f"table K_time (vectorised, per element of {VECTOR_POINTS})": median_seconds(
            lambda: table_stiffness(m, L0, angles, speeds, vertical, gravity=gravity), calls_per_repeat=1
        ) / VECTOR_POINTS,
        "exact K_time compiled (one solve)": median_seconds(
            lambda: numerical_stiffness(*scalar), calls_per_repeat=200
        ),
        f"exact K_time compiled batch (per element of {BATCH_POINTS})": median_seconds(
            lambda: numerical_stiffness_batch(*(a[:BATCH_POINTS] for a in (m, L0, angles, speeds, vertical)),
                                              gravity=gravity[:BATCH_POINTS]),
            calls_per_repeat=1, repeats=3,
        ) / BATCH_POINTS,
        "exact K_time scipy (one solve)": median_seconds(
            lambda: numerical_stiffness(*scalar, method="scipy"), calls_per_repeat=5
        ),
    }
    reference = timings["exact K_time scipy (one solve)"]
    width = max(len(name) for name in timings)
    print(f"median over {REPEATS} repeats; scalar point m={MASS} kg, L0={LEG} m, theta0=30 deg, u={SPEED} m/s, "
          f"vy0={VY} m/s; vectorised points uniform over the table's domain")
    print(f"{'estimate':<{width}}  {'time per estimate':>18}  {'ratio to scipy solve':>20}")
    for name, seconds in timings.items():
        print(f"{name:<{width}}  {seconds * 1e6:>15.3f} us  {seconds / reference:>20.2e}")
    speedup = reference / timings["exact K_time compiled (one solve)"]
    print(f"compiled solve is {speedup:.0f}x faster than scipy in this run")

    print()
    print(f"JIT: first calls in a fresh numba cache {cold_calls:.2f} s (imports {cold_import:.2f} s); "
          f"with the disk cache warm {warm_calls:.3f} s (imports {warm_import:.2f} s)")

    print()
    print("compiled vs scipy (both rtol 1e-10), relative difference of k:")
    for criterion in ("time", "symmetric"):
        for speed in (3.0, 10.0, 15.0):
            args = (MASS, 1.0, ANGLE, speed, VY)
            exact = numerical_stiffness(*args, criterion=criterion, rtol=1e-10, method="scipy").stiffness
            fast = numerical_stiffness(*args, criterion=criterion, rtol=1e-10).stiffness
            print(f"  {criterion:<9} u={speed:>4g} m/s: scipy {exact:.10g} N/m, compiled {fast:.10g} N/m, "
                  f"rel diff {abs(fast / exact - 1):.1e}")

    print()
    print(f"table vs compiled solver on {ERROR_POINTS} seeded random points (seed 1) over the domain:")
    sample = [a[:ERROR_POINTS] for a in domain_sample(ERROR_POINTS, seed=1)]
    for criterion in ("time", "symmetric"):
        exact = numerical_stiffness_batch(*sample[:5], gravity=sample[5], criterion=criterion).stiffness
        table, reason = table_stiffness(*sample[:5], gravity=sample[5], criterion=criterion, return_reason=True)
        both = np.isfinite(exact) & np.isfinite(table)
        error = np.abs(table[both] / exact[both] - 1)
        agree = np.mean(np.isfinite(exact) == np.isfinite(table))
        nan_reasons = dict(zip(*np.unique(reason[np.isnan(table)], return_counts=True), strict=True))
        print(f"  K_{criterion:<9}: max {100 * error.max():.3f} %, p99 {100 * np.quantile(error, 0.99):.4f} %, "
              f"median {100 * np.median(error):.5f} %; mask agrees on {100 * agree:.2f} % "
              f"(solver feasible {100 * np.mean(np.isfinite(exact)):.2f} %; table NaN reasons "
              f"{ {str(k): int(v) for k, v in nan_reasons.items()} })")


if __name__ == "__main__":
    main()
