"""Closed-form leg-stiffness estimates: TMM, TMM-implicit and HMM (spec sections 2 and 3).

Every function takes the touchdown state ``(mass, leg_length, touchdown_angle, forward_speed,
vertical_speed)`` positionally and ``gravity`` by keyword: SI units (kg, m, rad, m/s, m/s^2), the
angle a positive magnitude behind the vertical, the vertical speed negative downward. Arguments
broadcast like numpy arrays; a scalar input returns a ``float``, an array input an ``ndarray`` of
stiffness in N/m. Out-of-domain input raises ``ValueError`` naming the argument
(see :func:`slip_model.touchdown.validate_touchdown`).

All three aim at a symmetric stance of the nominal duration ``Ts0 = 2 L0 sin(theta0) / u``.

Each formula is written once, as a compiled scalar kernel of :mod:`slip_model.closed_form_kernels`: a
call with plain Python (or numpy) float scalars calls it directly (a few microseconds instead of the tens
that numpy's array machinery costs on one element), an array call runs it over the elements, with the
same validation and the same errors either way. A result that overflows or underflows the
normal float range raises a ``ValueError`` naming the most extreme argument, never returns inf or a
denormal.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from slip_model import closed_form_kernels as kernels
from slip_model.touchdown import extreme_argument, fast_scalar_touchdown, scalar_or_array, validate_touchdown

_NAMES = ("mass", "leg_length", "touchdown_angle", "forward_speed", "vertical_speed", "gravity")
#: Smallest normal float: a stiffness below it is underflow garbage, not a value.
_TINY = float(np.finfo(float).tiny)


class OutsideModelRangeError(ValueError):
    """The closed form has no positive stiffness at this (valid) touchdown: the model does not apply there.

    Why a subclass: a caller can tell the model's own limit from the named argument errors that every
    other ``ValueError`` of this module is.
    """


_NO_TMM_ROOT = "the TMM quadratic has no positive real root for this touchdown (outside the model's range)"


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

    ``A2 W^2 + A1 W + A0 = 0`` with ``W = omega^2 = k/m`` in 1/s^2.

    Attributes:
        D: ``L0 (cos theta0 - 1 + tan^2 theta0 / 2)``, m.
        E: ``g - u^2 / (L0 cos^2 theta0)``, m/s^2.
        F: ``vy0 - u sin theta0 / cos^2 theta0``, m/s.
        tau: ``Ts0 / 6``, s.
        A2: the quadratic's ``W^2`` coefficient, ``-D tau^3``.
        A1: its ``W`` coefficient, ``tau (3D - E tau^2 + 3F tau)``.
        A0: its constant term, ``3E tau - F``.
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
    flat = [np.ascontiguousarray(a).ravel() for a in td[1:]]
    with np.errstate(all="ignore"):
        terms = kernels.tmm_quadratic_array(*flat)
    return TMMCoefficients(*(term.reshape(td.mass.shape) for term in terms))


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
        mass: point mass m in kg.
        leg_length: rest length L0 in m.
        touchdown_angle: theta0 in rad, in (0, pi/2).
        forward_speed: u in m/s, > 0.
        vertical_speed: vy0 in m/s, <= 0.
        gravity: m/s^2.

    Returns:
        Stiffness in N/m (float for scalar input, ndarray otherwise).

    Raises:
        ValueError: an argument is out of its domain (named).
        OutsideModelRangeError: the quadratic has no positive real root at some input (the TMM does
            not apply there).
    """
    return _closed_form(kernels.TMM, "TMM", _NO_TMM_ROOT, mass, leg_length, touchdown_angle, forward_speed,
                        vertical_speed, gravity)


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
    return _closed_form(kernels.HMM, "HMM", "", mass, leg_length, touchdown_angle, forward_speed, vertical_speed,
                        gravity)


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
    return _closed_form(kernels.TMM_IMPLICIT, "TMM-implicit", _NO_IMPLICIT_ROOT, mass, leg_length, touchdown_angle,
                        forward_speed, vertical_speed, gravity)


#: The scalar kernel of each model code of :func:`slip_model.closed_form_kernels.closed_form_array`.
_SCALAR_KERNELS = {kernels.TMM: kernels.tmm_kernel, kernels.TMM_IMPLICIT: kernels.tmm_implicit_kernel,
                   kernels.HMM: kernels.hmm_kernel}


def _closed_form(
    model: int, label: str, no_root: str, mass: ArrayLike, leg_length: ArrayLike, touchdown_angle: ArrayLike,
    forward_speed: ArrayLike, vertical_speed: ArrayLike, gravity: ArrayLike,
) -> float | NDArray[np.float64]:
    """The stiffness (N/m) of the kernel ``model``, scalar or element-wise, with the module's errors.

    Order of the errors, as for one element so for an array (first offending element): a bad argument,
    terms too extreme to be finite (naming the most extreme argument), no root (``no_root``), a
    stiffness that is not a finite normal float.
    """
    fast = fast_scalar_touchdown(mass, leg_length, touchdown_angle, forward_speed, vertical_speed, gravity)
    if fast is not None:
        status, stiffness = _SCALAR_KERNELS[model](*fast)
        if status == kernels.TERMS_NOT_FINITE:
            _check_result(math.nan, fast, label)
        if status == kernels.NO_ROOT:
            raise OutsideModelRangeError(no_root)
        return _check_result(stiffness, fast, label)
    td = validate_touchdown(mass, leg_length, touchdown_angle, forward_speed, vertical_speed, gravity)
    flat = [np.ascontiguousarray(a).ravel() for a in td]
    status, stiffness = kernels.closed_form_array(model, *flat)
    extreme = np.flatnonzero(status == kernels.TERMS_NOT_FINITE)
    if extreme.size:
        _check_result(math.nan, tuple(float(a[extreme[0]]) for a in flat), label)
    if np.any(status == kernels.NO_ROOT):
        raise OutsideModelRangeError(no_root)
    return scalar_or_array(_check_results(stiffness.reshape(td.mass.shape), td, label))
