"""What every law of the controller shares: Python's ``max``, ``min`` and ``x ** 2`` in compiled code, and the
sources its compiled code is built from.

Why Python's semantics: the benchmark's reference hops (``tests/data/golden_hops*.json``) are what these
operations give. Python's ``max(a, b)`` keeps ``a`` unless ``b`` is strictly larger and ``min(a, b)`` unless it is
strictly smaller (so ties of signed zeros go the same way), and ``x ** 2`` is libm's ``pow(x, 2)``, which
differs from ``x * x`` in the last bit about once in a thousand: a last-bit difference in a landing grows over
some 40 hops into a different run (docs/design.md).
"""

from __future__ import annotations

from pathlib import Path

from numba import njit

from slip_env import mujoco_native
from slip_model.numba_cache import drop_stale_cache

#: Every file of the controller package, and the MuJoCo declarations its laws call: a compiled law holds the
#: code of the laws it calls, so its cache follows all of them (``slip_model.numba_cache.drop_stale_cache``).
SOURCES: tuple[Path, ...] = (*sorted(Path(__file__).resolve().parent.glob("*.py")), Path(mujoco_native.__file__))


def drop_stale_law_cache(module_globals: dict) -> None:
    """Drop the numba cache of the law module whose ``globals()`` these are unless it was built from the present
    :data:`SOURCES` and MuJoCo version (called at the end of each module, before any law runs)."""
    drop_stale_cache(module_globals, depends_on=SOURCES, key=mujoco_native.CACHE_KEY)


@njit(cache=True)
def py_max(a: float, b: float) -> float:
    """Python's ``max(a, b)``: ``a`` unless ``b`` is strictly larger."""
    return b if b > a else a


@njit(cache=True)
def py_min(a: float, b: float) -> float:
    """Python's ``min(a, b)``: ``a`` unless ``b`` is strictly smaller."""
    return b if b < a else a


@njit(cache=True)
def squared(p, x: float) -> float:
    """``x ** 2`` as Python computes it, libm's ``pow(x, 2)``: with the exponent a run-time value
    (``p.square_exponent``, 2.0), LLVM cannot turn it into ``x * x``."""
    return x**p.square_exponent


drop_stale_law_cache(globals())
