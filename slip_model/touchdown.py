"""The touchdown state shared by every stance model: its validation and the nominal stance time.

A touchdown is ``(mass, leg_length, touchdown_angle, forward_speed, vertical_speed)`` plus
``gravity``: SI units, the angle a positive magnitude in radians (the leg is at ``-touchdown_angle``
behind the vertical), ``vertical_speed`` negative downward. Every model validates it here so that a bad
argument fails the same way everywhere: a ``ValueError`` that names the argument.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

_FAST_TYPES = (float, int, np.float64)
_HALF_PI = math.pi / 2


class Touchdown(NamedTuple):
    """Validated touchdown arrays, broadcast to one common shape (SI units, radians).

    Attributes:
        mass: point mass m, kg.
        leg_length: leg rest length L0, m.
        touchdown_angle: leg angle theta0 behind the vertical, rad.
        forward_speed: u, m/s.
        vertical_speed: vy0, m/s (negative = downward).
        gravity: g, m/s^2.
    """

    mass: NDArray[np.float64]
    leg_length: NDArray[np.float64]
    touchdown_angle: NDArray[np.float64]
    forward_speed: NDArray[np.float64]
    vertical_speed: NDArray[np.float64]
    gravity: NDArray[np.float64]


def _reject_non_numbers(name: str, value: object) -> None:
    # numpy would read True as 1.0 and "0.6" as 0.6: a caller's type error must not become a number.
    if isinstance(value, (bool, np.bool_, str, bytes)):
        raise ValueError(f"{name} must be a real number or array of them, got {value!r}")
    if isinstance(value, (np.ndarray, list, tuple)) and np.asarray(value).dtype.kind in "bUSO":
        raise ValueError(f"{name} must be a real number or array of them, got {value!r}")


def _as_float_array(name: str, value: ArrayLike) -> NDArray[np.float64]:
    _reject_non_numbers(name, value)
    try:
        array = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be a real number or array of them, got {value!r}") from exc
    if not np.all(np.isfinite(array)):
        raise ValueError(f"{name} must be finite, got {value!r}")
    return array


def positive_scalar(name: str, value: float, unit: str) -> float:
    """``value`` as a float, or a ``ValueError`` naming ``name`` unless it is a finite number > 0."""
    _reject_non_numbers(name, value)
    try:
        number = float(value)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be a real number in {unit}, got {value!r}") from exc
    if not math.isfinite(number) or number <= 0:
        raise ValueError(f"{name} must be finite and > 0 {unit}, got {value!r}")
    return number


def validate_touchdown(
    mass: ArrayLike,
    leg_length: ArrayLike,
    touchdown_angle: ArrayLike,
    forward_speed: ArrayLike,
    vertical_speed: ArrayLike,
    gravity: ArrayLike = 9.81,
) -> Touchdown:
    """Check a touchdown state and broadcast it.

    Args:
        mass: point mass in kg, > 0.
        leg_length: leg rest length L0 in m, > 0.
        touchdown_angle: leg angle behind the vertical at touchdown in rad, in (0, pi/2).
        forward_speed: horizontal speed u at touchdown in m/s, > 0.
        vertical_speed: vertical speed vy0 at touchdown in m/s, <= 0 (negative = downward).
        gravity: gravitational acceleration in m/s^2, >= 0.

    Returns:
        The six values as float arrays of one broadcast shape.

    Raises:
        ValueError: naming the first argument that is non-finite, out of its domain, or does not
            broadcast with the others.
    """
    values = {
        "mass": _as_float_array("mass", mass),
        "leg_length": _as_float_array("leg_length", leg_length),
        "touchdown_angle": _as_float_array("touchdown_angle", touchdown_angle),
        "forward_speed": _as_float_array("forward_speed", forward_speed),
        "vertical_speed": _as_float_array("vertical_speed", vertical_speed),
        "gravity": _as_float_array("gravity", gravity),
    }
    checks = {
        "mass": (lambda a: a > 0, "must be > 0 kg"),
        "leg_length": (lambda a: a > 0, "must be > 0 m"),
        "touchdown_angle": (lambda a: (a > 0) & (a < math.pi / 2), "must be in (0, pi/2) rad"),
        "forward_speed": (lambda a: a > 0, "must be > 0 m/s"),
        "vertical_speed": (lambda a: a <= 0, "must be <= 0 m/s (downward or zero at touchdown)"),
        "gravity": (lambda a: a >= 0, "must be >= 0 m/s^2"),
    }
    for name, (ok, rule) in checks.items():
        if not np.all(ok(values[name])):
            raise ValueError(f"{name} {rule}, got {values[name].tolist()!r}")
    try:
        broadcast = np.broadcast_arrays(*values.values())
    except ValueError as exc:
        shapes = ", ".join(f"{name}{np.shape(v)}" for name, v in values.items())
        raise ValueError(f"touchdown arguments do not broadcast together: {shapes}") from exc
    return Touchdown(*(np.array(b, dtype=float) for b in broadcast))


def fast_scalar_touchdown(
    m: object, L0: object, theta0: object, u: object, vy0: object, g: object
) -> tuple[float, float, float, float, float, float] | None:
    """The six touchdown scalars as floats when all are plain in-domain numbers, else None.

    Why: validating six Python floats with comparisons costs well under a microsecond; out-of-domain or
    non-float input returns None so that :func:`validate_touchdown` raises its usual named error.
    """
    types = _FAST_TYPES
    if not (type(m) in types and type(L0) in types and type(theta0) in types and type(u) in types
            and type(vy0) in types and type(g) in types):
        return None
    # Chained comparisons are False for NaN; the upper bounds reject inf.
    if (0 < m < math.inf and 0 < L0 < math.inf and 0 < theta0 < _HALF_PI and 0 < u < math.inf
            and -math.inf < vy0 <= 0 and 0 <= g < math.inf):
        return float(m), float(L0), float(theta0), float(u), float(vy0), float(g)
    return None


def scalar_touchdown(
    mass: float, leg_length: float, touchdown_angle: float, forward_speed: float, vertical_speed: float, gravity: float
) -> tuple[float, float, float, float, float, float]:
    """One touchdown of six scalars, validated, as floats; a ``ValueError`` names a bad or non-scalar argument."""
    raw = (mass, leg_length, touchdown_angle, forward_speed, vertical_speed, gravity)
    fast = fast_scalar_touchdown(*raw)
    if fast is not None:
        return fast  # plain in-domain floats: numpy's validation would cost more than a compiled stance
    td = validate_touchdown(*raw)
    for name, value in zip(td._fields, raw, strict=True):
        if np.ndim(value) != 0:
            raise ValueError(f"{name} must be a scalar for a single stance, got shape {np.shape(value)}")
    return tuple(float(v) for v in td)  # type: ignore[return-value]


def nominal_stance_time(leg_length: ArrayLike, touchdown_angle: ArrayLike, forward_speed: ArrayLike) -> ArrayLike:
    """The symmetric uniform-speed stance time ``Ts0 = 2 L0 sin(theta0) / u`` in s.

    Args:
        leg_length: L0 in m.
        touchdown_angle: theta0 in rad.
        forward_speed: u in m/s.

    Scalars give a float computed with ``math.sin``, arrays an array; the one home of this formula.
    """
    if all(isinstance(v, int | float) for v in (leg_length, touchdown_angle, forward_speed)):
        return 2.0 * leg_length * math.sin(touchdown_angle) / forward_speed
    return 2.0 * np.asarray(leg_length) * np.sin(touchdown_angle) / np.asarray(forward_speed)


def extreme_argument(values: dict[str, float]) -> str:
    """The name of the value farthest from 1 in orders of magnitude (zeros ignored).

    Why: when a result overflows or underflows, the error names the argument most likely responsible.
    """
    magnitudes = {name: abs(math.log10(abs(v))) for name, v in values.items() if v != 0 and math.isfinite(v)}
    return max(magnitudes, key=magnitudes.__getitem__) if magnitudes else next(iter(values))


def scalar_or_array(array: NDArray[np.float64]) -> float | NDArray[np.float64]:
    """A 0-d result as a Python float, anything else unchanged."""
    return float(array) if np.ndim(array) == 0 else array
