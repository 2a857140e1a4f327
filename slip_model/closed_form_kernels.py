"""The closed-form stiffness formulas, each written once as a numba scalar kernel: TMM, TMM-implicit and HMM.

Every kernel takes the touchdown ``(m, L0, theta0, u, vy0, g)`` as floats (SI units: kg, m, rad, m/s,
m/s, m/s^2) and returns ``(status, stiffness)`` in N/m for the mass ``m``: :data:`OK`, or
:data:`TERMS_NOT_FINITE` (an intermediate term overflowed: the input is too extreme) or :data:`NO_ROOT`
(the model has no positive stiffness there), with NaN. One definition serves every caller: the scalar
path of :mod:`slip_model.stiffness` calls a kernel directly (a compiled call costs less than the same
formula in ``math``), its array path runs :func:`closed_form_array` over the elements, and the compiled
solver of :mod:`slip_model.stance_compiled` calls them with ``m = 1`` for ``w = k/m`` (1/s^2). Why:
three spellings of one formula (vectorised, scalar, compiled) drift apart at the first fix; the
cancellation-free forms below were each fixed in one of them first.

Every kernel is compiled with ``cache=True`` (the first call in a fresh environment pays the JIT
compilation, later processes load it from disk) and numpy's error model: a division by an underflowed
zero gives inf or NaN, which the kernels report as :data:`TERMS_NOT_FINITE`, never a ZeroDivisionError.
"""

from __future__ import annotations

import math

import numba
import numpy as np

#: Status codes of the kernels.
OK, TERMS_NOT_FINITE, NO_ROOT = 0, 1, 2
#: Model codes of :func:`closed_form_array`.
TMM, TMM_IMPLICIT, HMM = 0, 1, 2

#: Step, in units of the phase ``omega Ts0 / 2`` (rad), of the outward scan for a sign change.
_PHASE_SCAN_STEP = 0.01
#: The scan stays inside (0, 2 pi): beyond that the root is another half-period branch.
_PHASE_SCAN_LIMIT = 2.0 * math.pi


@numba.njit(cache=True, error_model="numpy")
def tmm_symmetry_terms(L0, theta0, u, vy0, g):
    """``(D, E, F)`` of the symmetry equation (spec section 3 step 6): m, m/s^2, m/s."""
    cos0, tan0 = math.cos(theta0), math.tan(theta0)
    D = L0 * (cos0 - 1.0 + 0.5 * tan0 * tan0)
    E = g - u * u / (L0 * cos0 * cos0)
    F = vy0 - u * math.sin(theta0) / (cos0 * cos0)
    return D, E, F


@numba.njit(cache=True, error_model="numpy")
def tmm_quadratic(L0, theta0, u, vy0, g):
    """``(D, E, F, tau, A2, A1, A0)`` of spec section 3 steps 6 and 8; ``A2 W^2 + A1 W + A0 = 0``, ``W = k/m``.

    ``tau = Ts0 / 6`` in s with ``Ts0 = 2 L0 sin(theta0) / u``. ``A0`` is ``3 E tau - F`` (spec step 8)
    in closed form, ``g L0 sin(theta0) / u - vy0``: two terms of ~u*theta0 cancel in the spec's form,
    and at a huge speed their rounding left A0 <= 0, a TMM "without a root" where it always has one.
    """
    D, E, F = tmm_symmetry_terms(L0, theta0, u, vy0, g)
    tau = 2.0 * L0 * math.sin(theta0) / u / 6.0
    A2 = -D * (tau * tau * tau)
    A1 = tau * (3.0 * D - E * tau * tau + 3.0 * F * tau)
    A0 = g * L0 * math.sin(theta0) / u - vy0
    return D, E, F, tau, A2, A1, A0


@numba.njit(cache=True, error_model="numpy")
def positive_tmm_root(A2, A1, A0):
    """The positive root W of ``A2 W^2 + A1 W + A0`` (A2 < 0 < A0), NaN if none.

    Why this form: ``2 A0 / (-A1 + sqrt(...))`` loses every digit when A1 > 0 (touchdown angles beyond
    ~55 deg, huge speeds), so that sign takes the other, equivalent form.
    """
    disc = A1 * A1 - 4.0 * A2 * A0
    if not disc >= 0.0:
        return math.nan
    root = math.sqrt(disc)
    if A1 <= 0.0:
        return 2.0 * A0 / (-A1 + root) if -A1 + root != 0.0 else math.nan
    return (A1 + root) / (-2.0 * A2) if A2 != 0.0 else math.nan


@numba.njit(cache=True, error_model="numpy")
def tmm_kernel(m, L0, theta0, u, vy0, g):
    """The paper's TMM stiffness ``m W`` (N/m), W the quadratic's positive root (spec section 3 step 8)."""
    D, E, F, tau, A2, A1, A0 = tmm_quadratic(L0, theta0, u, vy0, g)
    if not (math.isfinite(D) and math.isfinite(E) and math.isfinite(F) and math.isfinite(tau)
            and math.isfinite(A2) and math.isfinite(A1) and math.isfinite(A0)):
        return TERMS_NOT_FINITE, math.nan
    W = positive_tmm_root(A2, A1, A0)
    if not (math.isfinite(W) and W > 0.0):
        return NO_ROOT, math.nan
    return OK, m * W


@numba.njit(cache=True, error_model="numpy")
def hmm_kernel(m, L0, theta0, u, vy0, g):
    """The HMM stiffness ``m (pi / Ts0)^2`` (N/m): half a vertical oscillation lasts ``Ts0`` (spec section 2)."""
    rate = math.pi * u / (2.0 * L0 * math.sin(theta0))  # pi / Ts0, 1/s
    return OK, m * rate * rate


@numba.njit(cache=True, error_model="numpy")
def _symmetry_residual(phase, D, E, F, stance_time):
    # omega^2 * (C1 sin(phase) - C2 cos(phase)); the omega^2 factor removes the 1/omega poles.
    omega = 2.0 * phase / stance_time
    return (D * omega**2 + E) * math.sin(phase) - F * omega * math.cos(phase)


@numba.njit(cache=True, error_model="numpy")
def nearest_symmetry_phase(D, E, F, stance_time):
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


@numba.njit(cache=True, error_model="numpy")
def tmm_implicit_kernel(m, L0, theta0, u, vy0, g):
    """TMM without the triple-angle truncation (spec section 3 step 7): ``m omega^2`` (N/m), ``omega`` from the
    root of ``C1(omega) sin(omega Ts0/2) = C2(omega) cos(omega Ts0/2)`` nearest ``omega = pi/Ts0``."""
    D, E, F = tmm_symmetry_terms(L0, theta0, u, vy0, g)
    stance_time = 2.0 * L0 * math.sin(theta0) / u
    if not (math.isfinite(D) and math.isfinite(E) and math.isfinite(F) and math.isfinite(stance_time)
            and stance_time > 0.0):
        return TERMS_NOT_FINITE, math.nan
    phase = nearest_symmetry_phase(D, E, F, stance_time)
    if not math.isfinite(phase):
        return NO_ROOT, math.nan
    omega = 2.0 * phase / stance_time
    return OK, m * omega * omega


@numba.njit(cache=True, error_model="numpy")
def closed_form_array(model, m, L0, theta0, u, vy0, g):
    """The kernel of ``model`` (:data:`TMM`, :data:`TMM_IMPLICIT`, :data:`HMM`) over 1-D arrays of equal length.

    Returns ``(status, stiffness)`` arrays (int64 codes, N/m).
    """
    n = m.shape[0]
    status = np.empty(n, dtype=np.int64)
    stiffness = np.empty(n)
    for i in range(n):
        if model == TMM:
            status[i], stiffness[i] = tmm_kernel(m[i], L0[i], theta0[i], u[i], vy0[i], g[i])
        elif model == TMM_IMPLICIT:
            status[i], stiffness[i] = tmm_implicit_kernel(m[i], L0[i], theta0[i], u[i], vy0[i], g[i])
        else:
            status[i], stiffness[i] = hmm_kernel(m[i], L0[i], theta0[i], u[i], vy0[i], g[i])
    return status, stiffness


@numba.njit(cache=True, error_model="numpy")
def tmm_quadratic_array(L0, theta0, u, vy0, g):
    """:func:`tmm_quadratic` over 1-D arrays of equal length: a ``(7, n)`` array of its terms."""
    n = L0.shape[0]
    terms = np.empty((7, n))
    for i in range(n):
        D, E, F, tau, A2, A1, A0 = tmm_quadratic(L0[i], theta0[i], u[i], vy0[i], g[i])
        terms[0, i], terms[1, i], terms[2, i], terms[3, i] = D, E, F, tau
        terms[4, i], terms[5, i], terms[6, i] = A2, A1, A0
    return terms
