"""The exact SLIP stance and the stiffness search, compiled with numba (the fast path of spec section 1).

Same equations, events and outcomes as :mod:`slip_model.stance` (which integrates with scipy's DOP853 and
stays the reference), but a fixed-step classical RK4 in machine code: the step is a fixed fraction of
the fastest time scale of the stance (``1/omega``, ``L0/u``, ``sqrt(L0/g)``), and an event is located
inside the step where its sign changed by a regula-falsi search over the length of one RK4 sub-step,
so the event time carries the integrator's own accuracy rather than an interpolant's. Why: one scipy
stance costs milliseconds of Python overhead; this one costs tens of microseconds, which makes exact
stiffness affordable in sweeps, tables and controllers.

The search works on ``w = omega^2 = k/m`` (1/s^2), so mass only scales the answer. It is a bracketed
secant search on ``log w``: every stance narrows a bracket (too soft / too stiff, as in
:func:`slip_model.stance.numerical_stiffness`), a secant step through the last two liftoff residuals is
taken when it falls inside the bracket, and a geometric bisection (or a factor-8 expansion while the
bracket is open) replaces it otherwise.

Every kernel is compiled with ``cache=True``: the first call in a fresh environment pays the JIT
compilation (see ``benchmarks/bench_stiffness.py``), later processes load it from disk.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from slip_model import closed_form_kernels
from slip_model.closed_form_kernels import OK, hmm_kernel, tmm_kernel
from slip_model.numba_cache import drop_stale_cache

#: RK4 steps per fastest time scale of the stance: sets the stance-time accuracy (~1e-10 relative).
STEPS_PER_TIME_SCALE = 100.0
#: A stance falls when the mass drops below this fraction of the leg rest length (as the scipy path).
FALL_HEIGHT_FRACTION = 0.01
#: Regula-falsi iterations that locate an event inside one step.
_EVENT_ITERATIONS = 60

# Outcome codes of the stance kernel (the order of slip_model.stance.StanceOutcome).
LIFTOFF, FALL, BOUNCE_BACK, TIMEOUT = 0, 1, 2, 3
# Status codes of the search kernel.
CONVERGED, NO_SOLUTION, OUT_OF_RANGE, NOT_CONVERGED = 0, 1, 2, 3
# Criterion codes.
TIME, SYMMETRIC = 0, 1

#: Largest factor by which one update may change k while the bracket is open on that side.
_MAX_STEP_LOG = math.log(8.0)
#: The search gives up outside this range of ``k / (m max(g, 1) / L0)`` (as the scipy path).
_DIMENSIONLESS_RANGE = (1e-3, 1e9)


@numba.njit(cache=True, inline="always")
def _rk4(x, y, vx, vy, h, w, L0, g):
    # One classical RK4 step of the stance ODE (state x, y, vx, vy).
    s1 = w * (L0 / math.sqrt(x * x + y * y) - 1.0)
    k1x, k1y, k1vx, k1vy = vx, vy, s1 * x, s1 * y - g
    x2, y2 = x + 0.5 * h * k1x, y + 0.5 * h * k1y
    vx2, vy2 = vx + 0.5 * h * k1vx, vy + 0.5 * h * k1vy
    s2 = w * (L0 / math.sqrt(x2 * x2 + y2 * y2) - 1.0)
    k2x, k2y, k2vx, k2vy = vx2, vy2, s2 * x2, s2 * y2 - g
    x3, y3 = x + 0.5 * h * k2x, y + 0.5 * h * k2y
    vx3, vy3 = vx + 0.5 * h * k2vx, vy + 0.5 * h * k2vy
    s3 = w * (L0 / math.sqrt(x3 * x3 + y3 * y3) - 1.0)
    k3x, k3y, k3vx, k3vy = vx3, vy3, s3 * x3, s3 * y3 - g
    x4, y4 = x + h * k3x, y + h * k3y
    vx4, vy4 = vx + h * k3vx, vy + h * k3vy
    s4 = w * (L0 / math.sqrt(x4 * x4 + y4 * y4) - 1.0)
    k4x, k4y, k4vx, k4vy = vx4, vy4, s4 * x4, s4 * y4 - g
    c = h / 6.0
    return (
        x + c * (k1x + 2.0 * k2x + 2.0 * k3x + k4x),
        y + c * (k1y + 2.0 * k2y + 2.0 * k3y + k4y),
        vx + c * (k1vx + 2.0 * k2vx + 2.0 * k3vx + k4vx),
        vy + c * (k1vy + 2.0 * k2vy + 2.0 * k3vy + k4vy),
    )


@numba.njit(cache=True, inline="always")
def _event_value(kind, x, y, vx, vy, L0, sin0, cos0):
    # 0 liftoff (l - L0), 1 fall (height above the fall line), 2 touchdown line, 3 l l', 4 vy.
    if kind == 0:
        return math.sqrt(x * x + y * y) - L0
    if kind == 1:
        return y - FALL_HEIGHT_FRACTION * L0
    if kind == 2:
        return x * cos0 + y * sin0
    if kind == 3:
        return x * vx + y * vy
    return vy


@numba.njit(cache=True)
def _locate(kind, x, y, vx, vy, h, f0, f1, w, L0, g, sin0, cos0):
    """The sub-step ``dt`` in [0, h] where event ``kind`` is zero, by Illinois regula falsi."""
    a, b, fa, fb = 0.0, h, f0, f1
    side = 0
    c = b
    for _ in range(_EVENT_ITERATIONS):
        c = b - fb * (b - a) / (fb - fa) if fb != fa else 0.5 * (a + b)
        if not (a < c < b):
            c = 0.5 * (a + b)
        xc, yc, vxc, vyc = _rk4(x, y, vx, vy, c, w, L0, g)
        fc = _event_value(kind, xc, yc, vxc, vyc, L0, sin0, cos0)
        if fc == 0.0 or (b - a) <= 1e-15 * h:
            return c
        if (fc > 0.0) == (fb > 0.0):
            b, fb = c, fc
            if side == 1:
                fa *= 0.5
            side = 1
        else:
            a, fa = c, fc
            if side == -1:
                fb *= 0.5
            side = -1
    return c


@numba.njit(cache=True)
def stance_kernel(w, L0, theta0, u, vy0, g):
    """One exact stance at ``w = k/m`` (1/s^2); SI units, angle in rad.

    Returns ``(outcome, stance_time, x, y, vx, vy, min_leg_length, min_height)`` at the terminal
    event: outcome code (LIFTOFF, FALL, BOUNCE_BACK, TIMEOUT), s, m, m, m/s, m/s, m, m.
    """
    sin0, cos0 = math.sin(theta0), math.cos(theta0)
    x, y, vx, vy = -L0 * sin0, L0 * cos0, u, vy0
    omega = math.sqrt(w)
    scale = min(1.0 / omega, L0 / u)
    free_fall = math.sqrt(2.0 * L0 / g) if g > 0.0 else math.inf
    if g > 0.0:
        scale = min(scale, math.sqrt(L0 / g))
    h = scale / STEPS_PER_TIME_SCALE
    time_cap = 20.0 * (math.pi / omega + min(free_fall, L0 / u) + L0 / u)
    check_line = u * cos0 + vy0 * sin0 > 0.0
    t = 0.0
    min_leg, min_y = L0, y
    f_leg = 0.0
    f_fall = y - FALL_HEIGHT_FRACTION * L0
    f_line = 0.0
    f_rate = x * vx + y * vy
    f_vy = vy
    first = True
    while t < time_cap:
        xn, yn, vxn, vyn = _rk4(x, y, vx, vy, h, w, L0, g)
        g_leg = math.sqrt(xn * xn + yn * yn) - L0
        g_fall = yn - FALL_HEIGHT_FRACTION * L0
        g_line = xn * cos0 + yn * sin0
        g_rate = xn * vxn + yn * vyn
        g_vy = vyn
        # Extrema for the auxiliary outputs: maximum compression (l l' crosses 0 upwards), lowest point.
        if f_rate < 0.0 <= g_rate:
            dt = _locate(3, x, y, vx, vy, h, f_rate, g_rate, w, L0, g, sin0, cos0)
            xe, ye, _, _ = _rk4(x, y, vx, vy, dt, w, L0, g)
            min_leg = min(min_leg, math.sqrt(xe * xe + ye * ye))
        if f_vy < 0.0 <= g_vy:
            dt = _locate(4, x, y, vx, vy, h, f_vy, g_vy, w, L0, g, sin0, cos0)
            _, ye, _, _ = _rk4(x, y, vx, vy, dt, w, L0, g)
            min_y = min(min_y, ye)
        # Terminal events: the earliest one inside this step wins.
        best_kind, best_dt = -1, h + 1.0
        if not first and f_leg < 0.0 <= g_leg:
            best_kind, best_dt = 0, _locate(0, x, y, vx, vy, h, f_leg, g_leg, w, L0, g, sin0, cos0)
        if f_fall > 0.0 >= g_fall:
            dt = _locate(1, x, y, vx, vy, h, f_fall, g_fall, w, L0, g, sin0, cos0)
            if dt < best_dt:
                best_kind, best_dt = 1, dt
        if check_line and not first and f_line > 0.0 >= g_line:
            dt = _locate(2, x, y, vx, vy, h, f_line, g_line, w, L0, g, sin0, cos0)
            if dt < best_dt:
                best_kind, best_dt = 2, dt
        if best_kind >= 0:
            xe, ye, vxe, vye = _rk4(x, y, vx, vy, best_dt, w, L0, g)
            min_leg = min(min_leg, math.sqrt(xe * xe + ye * ye))
            min_y = min(min_y, ye)
            outcome = best_kind
            if best_kind == 0 and vxe < 0.0 or best_kind == 2:
                outcome = BOUNCE_BACK
            return outcome, t + best_dt, xe, ye, vxe, vye, min_leg, min_y
        x, y, vx, vy = xn, yn, vxn, vyn
        f_leg, f_fall, f_line, f_rate, f_vy = g_leg, g_fall, g_line, g_rate, g_vy
        if first:
            f_line = g_line
            first = False
        t += h
    return TIMEOUT, t, x, y, vx, vy, min_leg, min_y


@numba.njit(cache=True)
def _residual(criterion, w, L0, theta0, u, vy0, g, nominal_time):
    # (relative residual or NaN when no liftoff, too_soft flag)
    outcome, t, x, y, vx, vy, _, _ = stance_kernel(w, L0, theta0, u, vy0, g)
    if outcome == LIFTOFF:
        r = (t - nominal_time) / nominal_time if criterion == TIME else (math.atan2(x, y) - theta0) / theta0
        return r, r > 0.0
    if outcome == BOUNCE_BACK:
        # Kicked backwards by the spring: too stiff; sinking back below the touchdown line: too soft.
        return math.nan, vx >= 0.0
    return math.nan, True


@numba.njit(cache=True)
def tmm_omega_squared(L0, theta0, u, vy0, g):
    """The TMM ``W = k/m`` (1/s^2) of spec section 3 step 8, or NaN where it has no positive root."""
    status, W = tmm_kernel(1.0, L0, theta0, u, vy0, g)
    if status == OK and math.isfinite(W):
        return W
    return math.nan


@numba.njit(cache=True)
def solve_kernel(criterion, w_init, L0, theta0, u, vy0, g, rtol, max_iterations):
    """Bracketed secant search on ``log w`` for the ``w = k/m`` (1/s^2) meeting ``criterion``.

    ``w_init <= 0`` or NaN starts from TMM (HMM where TMM has no root). Returns
    ``(status, w, iterations, evaluations, bisections, residual, w_low, w_high)``.
    """
    nominal_time = 2.0 * L0 * math.sin(theta0) / u
    if not w_init > 0.0:
        w_init = tmm_omega_squared(L0, theta0, u, vy0, g)
        if not w_init > 0.0:
            w_init = hmm_kernel(1.0, L0, theta0, u, vy0, g)[1]
    scale = max(g, 1.0) / L0
    z_min, z_max = math.log(_DIMENSIONLESS_RANGE[0] * scale), math.log(_DIMENSIONLESS_RANGE[1] * scale)
    z = math.log(w_init)
    z_low, z_high = -math.inf, math.inf
    z_prev, r_prev = math.nan, math.nan
    evaluations, bisections = 0, 0
    r = math.nan
    for iteration in range(max_iterations + 1):
        r, too_soft = _residual(criterion, math.exp(z), L0, theta0, u, vy0, g, nominal_time)
        evaluations += 1
        if r == r and abs(r) <= rtol:
            return CONVERGED, math.exp(z), iteration, evaluations, bisections, r, math.exp(z_low), math.exp(z_high)
        if iteration == max_iterations:
            break
        if too_soft and z > z_low:
            z_low = z
        elif not too_soft and z < z_high:
            z_high = z
        if z_high - z_low <= 1e-10:
            return NO_SOLUTION, math.exp(z), iteration, evaluations, bisections, r, math.exp(z_low), math.exp(z_high)
        z_next = math.nan
        if r == r:
            if r_prev == r_prev and r != r_prev:
                z_next = z - r * (z - z_prev) / (r - r_prev)
            else:
                # First liftoff: typical slopes over the domain, d(log Ts)/d(log k) ~ -1/4 and
                # d(theta_liftoff/theta0)/d(log k) ~ -1/2; the secant corrects them from the next step on.
                z_next = z + 4.0 * math.log1p(r) if criterion == TIME else z + 2.0 * r
            z_prev, r_prev = z, r
        if z_next == z_next and z_low < z_next < z_high and abs(z_next - z) <= _MAX_STEP_LOG:
            z = z_next
        elif math.isfinite(z_low) and math.isfinite(z_high):
            z = 0.5 * (z_low + z_high)
            bisections += 1
        elif math.isfinite(z_low):
            z = z_low + _MAX_STEP_LOG
            bisections += 1
        else:
            z = z_high - _MAX_STEP_LOG
            bisections += 1
        if not z_min <= z <= z_max:
            w_low, w_high = math.exp(z_low), math.exp(z_high)
            return OUT_OF_RANGE, math.exp(z), iteration + 1, evaluations, bisections, r, w_low, w_high
    return NOT_CONVERGED, math.exp(z), max_iterations, evaluations, bisections, r, math.exp(z_low), math.exp(z_high)


@numba.njit(cache=True, parallel=True)
def solve_batch_kernel(criterion, w_init, L0, theta0, u, vy0, g, rtol, max_iterations):
    """:func:`solve_kernel` over 1-D arrays of equal length, in parallel; returns (status, w, iterations)."""
    n = L0.shape[0]
    status = np.empty(n, dtype=np.int64)
    w = np.empty(n)
    iterations = np.empty(n, dtype=np.int64)
    for i in numba.prange(n):
        s, wi, it, _, _, _, _, _ = solve_kernel(
            criterion, w_init[i], L0[i], theta0[i], u[i], vy0[i], g[i], rtol, max_iterations
        )
        status[i] = s
        w[i] = wi
        iterations[i] = it
    return status, w, iterations


# Its kernels call closed_form_kernels': their cache must follow that file too (slip_model.numba_cache).
drop_stale_cache(globals(), depends_on=[closed_form_kernels.__file__])
