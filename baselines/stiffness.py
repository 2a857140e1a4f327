"""Closed-form leg-stiffness estimates: TMM, TMM-implicit and HMM (spec sections 2 and 3).

Every function takes the touchdown state ``(mass, leg_length, touchdown_angle, forward_speed,
vertical_speed)`` positionally and ``gravity`` by keyword: SI units (kg, m, rad, m/s, m/s^2), the
angle a positive magnitude behind the vertical, the vertical speed negative downward. Arguments
broadcast like numpy arrays; a scalar input returns a ``float``, an array input an ``ndarray`` of
stiffness in N/m. Out-of-domain input raises ``ValueError`` naming the argument
(see :func:`baselines.touchdown.validate_touchdown`).

All three aim at a symmetric stance of the nominal duration ``Ts0 = 2 L0 sin(theta0) / u``.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import brentq

from baselines.touchdown import nominal_stance_time, scalar_or_array, validate_touchdown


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
    A0 = 3.0 * E * tau - F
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
        ValueError: an argument is out of its domain (named), or the quadratic has no positive
            real root at some input (the TMM does not apply there).
    """
    c = tmm_coefficients(mass, leg_length, touchdown_angle, forward_speed, vertical_speed, gravity=gravity)
    discriminant = c.A1**2 - 4.0 * c.A2 * c.A0
    with np.errstate(invalid="ignore", divide="ignore"):
        omega_squared = 2.0 * c.A0 / (-c.A1 + np.sqrt(discriminant))
    if not np.all(np.isfinite(omega_squared) & (omega_squared > 0)):
        raise ValueError("the TMM quadratic has no positive real root for this touchdown (outside the model's range)")
    return scalar_or_array(np.asarray(mass, dtype=float) * omega_squared)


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
    td = validate_touchdown(mass, leg_length, touchdown_angle, forward_speed, vertical_speed, gravity)
    stance_time = nominal_stance_time(td.leg_length, td.touchdown_angle, td.forward_speed)
    return scalar_or_array(td.mass * (math.pi / stance_time) ** 2)


#: Step, in units of the phase ``omega Ts0 / 2`` (rad), of the outward scan for a sign change.
_PHASE_SCAN_STEP = 0.01
#: The scan stays inside (0, 2 pi): beyond that the root is another half-period branch.
_PHASE_SCAN_LIMIT = 2.0 * math.pi


def _symmetry_residual(phase: float, D: float, E: float, F: float, stance_time: float) -> float:
    # omega^2 * (C1 sin(phase) - C2 cos(phase)); the omega^2 factor removes the 1/omega poles.
    omega = 2.0 * phase / stance_time
    return (D * omega**2 + E) * math.sin(phase) - F * omega * math.cos(phase)


def _nearest_symmetry_phase(D: float, E: float, F: float, stance_time: float) -> float:
    """The root of the step-7 equation in ``phase = omega Ts0/2`` nearest pi/2 (rad)."""
    centre = math.pi / 2
    args = (D, E, F, stance_time)
    f_centre = _symmetry_residual(centre, *args)
    if f_centre == 0.0:
        return centre
    steps = int(centre / _PHASE_SCAN_STEP)
    for i in range(1, int(_PHASE_SCAN_LIMIT / _PHASE_SCAN_STEP)):
        for direction in (-1.0, 1.0):
            if direction < 0 and i >= steps:
                continue  # phase must stay positive
            inner = centre + direction * (i - 1) * _PHASE_SCAN_STEP
            outer = centre + direction * i * _PHASE_SCAN_STEP
            f_inner, f_outer = _symmetry_residual(inner, *args), _symmetry_residual(outer, *args)
            if f_inner * f_outer <= 0.0:
                low, high = sorted((inner, outer))
                return brentq(_symmetry_residual, low, high, args=args, xtol=1e-15, rtol=4 * np.finfo(float).eps)
    raise ValueError("the TMM symmetry equation has no root in omega Ts0/2 in (0, 2 pi) for this touchdown")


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
    ``omega = pi/Ts0``: an outward scan from there brackets a sign change, then Brent's method
    (``scipy.optimize.brentq``) refines it, element by element. Not in the paper.

    Args: as :func:`tmm_stiffness`.

    Raises:
        ValueError: a bad argument (named), or no root in ``0 < omega Ts0/2 < 2 pi``.
    """
    c = tmm_coefficients(mass, leg_length, touchdown_angle, forward_speed, vertical_speed, gravity=gravity)
    stance_time = 6.0 * c.tau
    masses = np.broadcast_to(np.asarray(mass, dtype=float), stance_time.shape)
    stiffness = np.empty_like(stance_time)
    for index in np.ndindex(stance_time.shape):
        phase = _nearest_symmetry_phase(float(c.D[index]), float(c.E[index]), float(c.F[index]), stance_time[index])
        omega = 2.0 * phase / stance_time[index]
        stiffness[index] = masses[index] * omega**2
    return scalar_or_array(stiffness)
