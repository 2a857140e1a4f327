"""Closed-form leg-stiffness estimates: TMM, TMM-implicit and HMM (spec sections 2 and 3).

Every function takes the touchdown state ``(mass, leg_length, touchdown_angle, forward_speed,
vertical_speed)`` positionally and ``gravity`` by keyword: SI units (kg, m, rad, m/s, m/s^2), the
angle a positive magnitude behind the vertical, the vertical speed negative downward. Arguments
broadcast like numpy arrays; a scalar input returns a ``float``, an array input an ``ndarray`` of
stiffness in N/m. Out-of-domain input raises ``ValueError`` naming the argument
(see :func:`slip_model.touchdown.validate_touchdown`).

All three aim at a symmetric stance of the nominal duration ``Ts0 = 2 L0 sin(theta0) / u``.

A call with plain Python (or numpy) float scalars takes a fast path in ``math`` (and, for TMM-implicit,
a numba-compiled root search): a few microseconds instead of the tens that numpy's array machinery costs
on one element, with the same validation and the same errors. A result that overflows or underflows the
normal float range raises a ``ValueError`` naming the most extreme argument, never returns inf or a
denormal.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numba
import numpy as np
from numpy.typing import ArrayLike, NDArray

from slip_model.stance_compiled import positive_tmm_root
from slip_model.touchdown import extreme_argument, nominal_stance_time, scalar_or_array, validate_touchdown

_NAMES = ("mass", "leg_length", "touchdown_angle", "forward_speed", "vertical_speed", "gravity")
_FAST_TYPES = (float, int, np.float64)
_HALF_PI = math.pi / 2
#: Smallest normal float: a stiffness below it is underflow garbage, not a value.
_TINY = float(np.finfo(float).tiny)


class OutsideModelRangeError(ValueError):
    """The closed form has no positive stiffness at this (valid) touchdown: the model does not apply there.

    Why a subclass: a caller can tell the model's own limit from the named argument errors that every
    other ``ValueError`` of this module is.
    """


_NO_TMM_ROOT = "the TMM quadratic has no positive real root for this touchdown (outside the model's range)"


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


def _check_result(stiffness: float, values: tuple[float, ...], model: str) -> float:
    """``stiffness`` (N/m) if a finite normal float > 0, else a ValueError naming the extreme argument."""
    if _TINY <= stiffness < math.inf:
        return stiffness
    name = extreme_argument(dict(zip(_NAMES, values, strict=True)))
    index = _NAMES.index(name)
    raise ValueError(
        f"{name}={values[index]!r} is too extreme for the {model}: its stiffness {stiffness!r} N/m is not a finite "
        "normal float"
    )


def _check_results(stiffness: NDArray[np.float64], td, model: str) -> NDArray[np.float64]:
    bad = ~((stiffness >= _TINY) & (stiffness < math.inf))
    if np.any(bad):
        index = tuple(np.argwhere(bad)[0])
        _check_result(float(stiffness[index]), tuple(float(a[index]) for a in td), model)
    return stiffness


class TMMCoefficients(NamedTuple):
    """The TMM intermediate terms of spec section 3 (arrays of the broadcast input shape).

    ``D`` in m, ``E`` in m/s^2, ``F`` in m/s, ``tau = Ts0/6`` in s; ``A2 W^2 + A1 W + A0 = 0`` with
    ``W = omega^2 = k/m`` in 1/s^2.
    """

    D: NDArray[np.float64]
    E: NDArray[np.float64]
    F: NDArray[np.float64]
    tau: NDArray[np.float64]
    A2: NDArray[np.float64]
    A1: NDArray[np.float64]
    A0: NDArray[np.float64]


def tmm_coefficients(
    mass: ArrayLike,
    leg_length: ArrayLike,
    touchdown_angle: ArrayLike,
    forward_speed: ArrayLike,
    vertical_speed: ArrayLike,
    *,
    gravity: float = 9.81,
) -> TMMCoefficients:
    """The terms D, E, F, tau and the quadratic's A2, A1, A0 (spec section 3 steps 6 and 8).

    Args: as :func:`tmm_stiffness`. Returns :class:`TMMCoefficients`.
    """
    td = validate_touchdown(mass, leg_length, touchdown_angle, forward_speed, vertical_speed, gravity)
    L0, theta0, u, vy0, g = td.leg_length, td.touchdown_angle, td.forward_speed, td.vertical_speed, td.gravity
    cos0, tan0 = np.cos(theta0), np.tan(theta0)
    D = L0 * (cos0 - 1.0 + tan0**2 / 2.0)
    E = g - u**2 / (L0 * cos0**2)
    F = vy0 - u * np.sin(theta0) / cos0**2
    tau = nominal_stance_time(L0, theta0, u) / 6.0
    A2 = -D * tau**3
    A1 = tau * (3.0 * D - E * tau**2 + 3.0 * F * tau)
    # 3 E tau - F (spec step 8) in closed form: two terms of ~u*theta0 cancel there, and at a
    # huge speed their rounding left A0 <= 0, a TMM "without a root" where it always has one.
    A0 = g * L0 * np.sin(theta0) / u - vy0
    return TMMCoefficients(D, E, F, tau, A2, A1, A0)


def tmm_stiffness(
    mass: ArrayLike,
    leg_length: ArrayLike,
    touchdown_angle: ArrayLike,
    forward_speed: ArrayLike,
    vertical_speed: ArrayLike,
    *,
    gravity: float = 9.81,
) -> float | NDArray[np.float64]:
    """The paper's triangle-motion-model stiffness in N/m (spec section 3 step 8).

    ``K_TMM = m * 2 A0 / (-A1 + sqrt(A1^2 - 4 A2 A0))``: the positive root of the triple-angle
    quadratic, written in the form that stays finite as ``A2 -> 0``.

    Args:
        mass: kg. leg_length: rest length L0 in m. touchdown_angle: theta0 in rad, in (0, pi/2).
        forward_speed: u in m/s, > 0. vertical_speed: vy0 in m/s, <= 0. gravity: m/s^2.

    Returns:
        Stiffness in N/m (float for scalar input, ndarray otherwise).

    Raises:
        ValueError: an argument is out of its domain (named).
        OutsideModelRangeError: the quadratic has no positive real root at some input (the TMM does
            not apply there).
    """
    fast = fast_scalar_touchdown(mass, leg_length, touchdown_angle, forward_speed, vertical_speed, gravity)
    if fast is not None:
        return _tmm_scalar(*fast)
    td = validate_touchdown(mass, leg_length, touchdown_angle, forward_speed, vertical_speed, gravity)
    with np.errstate(all="ignore"):
        c = tmm_coefficients(*td[:5], gravity=td.gravity)
        discriminant = c.A1**2 - 4.0 * c.A2 * c.A0
        root = np.sqrt(discriminant)
        # positive_tmm_root's cancellation-free form, element-wise.
        omega_squared = np.where(c.A1 <= 0, 2.0 * c.A0 / (-c.A1 + root), (c.A1 + root) / (-2.0 * c.A2))
    terms_finite = np.all([np.isfinite(term) for term in c], axis=0)
    if not np.all(terms_finite):
        index = tuple(np.argwhere(~terms_finite)[0])
        _check_result(math.nan, tuple(float(a[index]) for a in td), "TMM")
    if not np.all(np.isfinite(omega_squared) & (omega_squared > 0)):
        raise OutsideModelRangeError(_NO_TMM_ROOT)
    with np.errstate(over="ignore", under="ignore"):
        stiffness = td.mass * omega_squared
    return scalar_or_array(_check_results(stiffness, td, "TMM"))


def _tmm_scalar(m: float, L0: float, theta0: float, u: float, vy0: float, g: float) -> float:
    # The same formulas as tmm_coefficients / tmm_stiffness, in math on floats (no ** : it raises on overflow).
    cos0, sin0, tan0 = math.cos(theta0), math.sin(theta0), math.tan(theta0)
    D = L0 * (cos0 - 1.0 + tan0 * tan0 / 2.0)
    E = g - u * u / (L0 * cos0 * cos0)
    F = vy0 - u * sin0 / (cos0 * cos0)
    tau = 2.0 * L0 * sin0 / u / 6.0
    A2 = -D * (tau * tau * tau)
    A1 = tau * (3.0 * D - E * tau * tau + 3.0 * F * tau)
    A0 = g * L0 * sin0 / u - vy0  # = 3 E tau - F without its cancellation (see tmm_coefficients)
    if not all(math.isfinite(t) for t in (D, E, F, tau, A2, A1, A0)):
        _check_result(math.nan, (m, L0, theta0, u, vy0, g), "TMM")
    omega_squared = positive_tmm_root(A2, A1, A0)
    if not (math.isfinite(omega_squared) and omega_squared > 0):
        raise OutsideModelRangeError(_NO_TMM_ROOT)
    return _check_result(m * omega_squared, (m, L0, theta0, u, vy0, g), "TMM")


def hmm_stiffness(
    mass: ArrayLike,
    leg_length: ArrayLike,
    touchdown_angle: ArrayLike,
    forward_speed: ArrayLike,
    vertical_speed: ArrayLike,
    *,
    gravity: float = 9.81,
) -> float | NDArray[np.float64]:
    """The harmonic-motion-model stiffness ``K_HMM = m (pi / Ts0)^2`` in N/m (spec section 2).

    Half a vertical oscillation period lasts the nominal stance time ``Ts0``; ``vertical_speed``
    and ``gravity`` are validated but do not enter the formula.

    Args: as :func:`tmm_stiffness`.
    """
    fast = fast_scalar_touchdown(mass, leg_length, touchdown_angle, forward_speed, vertical_speed, gravity)
    if fast is not None:
        m, L0, theta0, u = fast[:4]
        rate = math.pi * u / (2.0 * L0 * math.sin(theta0))  # pi / Ts0, 1/s
        return _check_result(m * rate * rate, fast, "HMM")
    td = validate_touchdown(mass, leg_length, touchdown_angle, forward_speed, vertical_speed, gravity)
    with np.errstate(over="ignore", under="ignore", divide="ignore", invalid="ignore"):
        rate = math.pi * td.forward_speed / (2.0 * td.leg_length * np.sin(td.touchdown_angle))
        stiffness = td.mass * rate * rate
    return scalar_or_array(_check_results(stiffness, td, "HMM"))


#: Step, in units of the phase ``omega Ts0 / 2`` (rad), of the outward scan for a sign change.
_PHASE_SCAN_STEP = 0.01
#: The scan stays inside (0, 2 pi): beyond that the root is another half-period branch.
_PHASE_SCAN_LIMIT = 2.0 * math.pi


@numba.njit(cache=True)
def _symmetry_residual(phase, D, E, F, stance_time):
    # omega^2 * (C1 sin(phase) - C2 cos(phase)); the omega^2 factor removes the 1/omega poles.
    omega = 2.0 * phase / stance_time
    return (D * omega**2 + E) * math.sin(phase) - F * omega * math.cos(phase)


@numba.njit(cache=True)
def _nearest_symmetry_phase(D, E, F, stance_time):
    """The root of the step-7 equation in ``phase = omega Ts0/2`` nearest pi/2 (rad); NaN if none.

    An outward scan from pi/2 brackets the first sign change, then bisection refines it to the last
    bit. Why compiled: scipy's ``brentq`` costs ~10 us of call overhead per element and raises bare
    errors; here a non-finite residual just ends the scan.
    """
    centre = math.pi / 2
    f_centre = _symmetry_residual(centre, D, E, F, stance_time)
    if f_centre == 0.0:
        return centre
    if not math.isfinite(f_centre):
        return math.nan
    steps = int(centre / _PHASE_SCAN_STEP)
    # f at the previous scan point on each side (both start at the centre): each residual is evaluated once.
    f_previous = (f_centre, f_centre)
    for i in range(1, int(_PHASE_SCAN_LIMIT / _PHASE_SCAN_STEP)):
        for side in range(2):
            direction = -1.0 if side == 0 else 1.0
            if direction < 0 and i >= steps:
                continue  # phase must stay positive
            inner = centre + direction * (i - 1) * _PHASE_SCAN_STEP
            outer = centre + direction * i * _PHASE_SCAN_STEP
            f_inner = f_previous[side]
            f_outer = _symmetry_residual(outer, D, E, F, stance_time)
            f_previous = (f_outer, f_previous[1]) if side == 0 else (f_previous[0], f_outer)
            if not math.isfinite(f_outer):
                return math.nan
            if f_inner * f_outer <= 0.0:
                low, high, f_low = min(inner, outer), max(inner, outer), f_inner if inner < outer else f_outer
                for _ in range(200):
                    middle = 0.5 * (low + high)
                    if middle <= low or middle >= high:
                        break
                    f_middle = _symmetry_residual(middle, D, E, F, stance_time)
                    if f_middle == 0.0:
                        return middle
                    if (f_middle > 0.0) == (f_low > 0.0):
                        low, f_low = middle, f_middle
                    else:
                        high = middle
                return 0.5 * (low + high)
    return math.nan


@numba.njit(cache=True)
def _implicit_omega_squared(D, E, F, stance_time):
    # omega^2 = (2 phase / Ts0)^2, element-wise over 1-D arrays (NaN where no root).
    out = np.empty(D.shape[0])
    for i in range(D.shape[0]):
        omega = 2.0 * _nearest_symmetry_phase(D[i], E[i], F[i], stance_time[i]) / stance_time[i]
        out[i] = omega * omega
    return out


_NO_IMPLICIT_ROOT = "the TMM symmetry equation has no root in omega Ts0/2 in (0, 2 pi) for this touchdown"


def tmm_implicit_stiffness(
    mass: ArrayLike,
    leg_length: ArrayLike,
    touchdown_angle: ArrayLike,
    forward_speed: ArrayLike,
    vertical_speed: ArrayLike,
    *,
    gravity: float = 9.81,
) -> float | NDArray[np.float64]:
    """TMM without the triple-angle truncation (spec section 3 step 7), in N/m.

    Solves ``C1(omega) sin(omega Ts0/2) = C2(omega) cos(omega Ts0/2)`` for the root nearest
    ``omega = pi/Ts0``: an outward scan from there brackets a sign change, then bisection refines it,
    element by element (compiled with numba). Not in the paper.

    Args: as :func:`tmm_stiffness`.

    Raises:
        ValueError: a bad argument (named; also one so extreme that the terms overflow), or no root in
            ``0 < omega Ts0/2 < 2 pi``. Never a bare scipy or arithmetic error, never a RuntimeWarning.
    """
    fast = fast_scalar_touchdown(mass, leg_length, touchdown_angle, forward_speed, vertical_speed, gravity)
    if fast is not None:
        return _tmm_implicit_scalar(*fast)
    td = validate_touchdown(mass, leg_length, touchdown_angle, forward_speed, vertical_speed, gravity)
    with np.errstate(all="ignore"):
        c = tmm_coefficients(*td[:5], gravity=td.gravity)
    terms_finite = np.isfinite(c.D) & np.isfinite(c.E) & np.isfinite(c.F) & np.isfinite(c.tau) & (c.tau > 0)
    if not np.all(terms_finite):
        index = tuple(np.argwhere(~terms_finite)[0])
        _check_result(math.nan, tuple(float(a[index]) for a in td), "TMM-implicit")
    stance_time = 6.0 * c.tau
    omega_squared = _implicit_omega_squared(c.D.ravel(), c.E.ravel(), c.F.ravel(), stance_time.ravel())
    if not np.all(np.isfinite(omega_squared)):
        raise OutsideModelRangeError(_NO_IMPLICIT_ROOT)
    with np.errstate(all="ignore"):
        stiffness = td.mass * omega_squared.reshape(stance_time.shape)
    return scalar_or_array(_check_results(stiffness, td, "TMM-implicit"))


def _tmm_implicit_scalar(m: float, L0: float, theta0: float, u: float, vy0: float, g: float) -> float:
    cos0, sin0, tan0 = math.cos(theta0), math.sin(theta0), math.tan(theta0)
    D = L0 * (cos0 - 1.0 + tan0 * tan0 / 2.0)
    E = g - u * u / (L0 * cos0 * cos0)
    F = vy0 - u * sin0 / (cos0 * cos0)
    stance_time = 2.0 * L0 * sin0 / u
    values = (m, L0, theta0, u, vy0, g)
    if not (all(math.isfinite(t) for t in (D, E, F, stance_time)) and stance_time > 0):
        _check_result(math.nan, values, "TMM-implicit")
    phase = _nearest_symmetry_phase(D, E, F, stance_time)
    if not math.isfinite(phase):
        raise OutsideModelRangeError(_NO_IMPLICIT_ROOT)
    omega = 2.0 * phase / stance_time
    return _check_result(m * omega * omega, values, "TMM-implicit")
