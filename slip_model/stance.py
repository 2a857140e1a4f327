"""The exact SLIP stance (spec section 1), integrated with ``scipy.integrate.solve_ivp``.

Point mass ``m`` on a massless spring leg of rest length ``L0`` and stiffness ``k``, foot at the
origin, ``x`` forward, ``y`` up:

    x'' = (k/m) (L0/l - 1) x,    y'' = (k/m) (L0/l - 1) y - g,    l = sqrt(x^2 + y^2)

from ``x = -L0 sin(theta0)``, ``y = L0 cos(theta0)``, ``x' = u``, ``y' = vy0``. The stance ends at
the first terminal event:

* ``liftoff``: the leg is back at ``L0`` while extending (``l' > 0``) and the mass moves forward;
* ``fall``: the mass drops to ``FALL_HEIGHT_FRACTION * L0`` above the ground (the leg has collapsed
  or lies nearly flat);
* ``bounce_back``: the leg angle returns to ``-theta0`` with the mass moving backwards over the
  touchdown line, or the leg lifts off while the mass moves backwards;
* ``timeout``: none of these within the time cap (a safety net; not expected for k > 0).

:func:`numerical_stiffness` finds the stiffness that meets a stance criterion: by default a bracketed secant
search around the compiled RK4 stance of :mod:`slip_model.stance_compiled` (microseconds per stance), or with
``method="scipy"`` the paper's safeguarded Newton search around this module's DOP853 integrator (the reference).
"""

from __future__ import annotations

import dataclasses
import enum
import math
from typing import Any

import numpy as np
from scipy.integrate import solve_ivp

from slip_model import stance_compiled
from slip_model.touchdown import extreme_argument, nominal_stance_time, positive_scalar, scalar_touchdown

#: Relative and absolute tolerances of the stance integration (DOP853): tight enough that the
#: Newton search's finite-difference derivative (relative step 1e-6) stays clean.
RTOL = 1e-11
ATOL = 1e-12
#: A stance falls when the mass drops below this fraction of the leg rest length.
FALL_HEIGHT_FRACTION = 0.01


class StanceOutcome(enum.StrEnum):
    """How a stance ended."""

    LIFTOFF = "liftoff"
    FALL = "fall"
    BOUNCE_BACK = "bounce_back"
    TIMEOUT = "timeout"


@dataclasses.dataclass(frozen=True)
class StanceResult:
    """One integrated stance. SI units; angles in rad from the vertical, positive ahead of it.

    Attributes:
        outcome: how the stance ended (:class:`StanceOutcome`, a ``str``).
        stance_time: time from touchdown to the terminal event, s.
        liftoff_angle: leg angle at the terminal event, rad (the liftoff angle for a liftoff).
        liftoff_velocity: ``(vx, vy)`` of the mass at the terminal event, m/s.
        liftoff_position: ``(x, y)`` of the mass at the terminal event, m (foot at the origin).
        max_compression: largest ``L0 - l`` during the stance, m.
        peak_leg_force: largest spring force ``k (L0 - l)`` along the leg, N.
        min_height: lowest height ``y`` of the mass during the stance, m.
        stiffness: the leg stiffness used, N/m.
        solution: the ``solve_ivp`` result (state ``[x, y, vx, vy]``; ``.sol`` is the dense
            interpolant when requested), kept for plotting; excluded from equality.
    """

    outcome: StanceOutcome
    stance_time: float
    liftoff_angle: float
    liftoff_velocity: tuple[float, float]
    liftoff_position: tuple[float, float]
    max_compression: float
    peak_leg_force: float
    min_height: float
    stiffness: float
    solution: Any = dataclasses.field(default=None, repr=False, compare=False)

    @classmethod
    def at_end(
        cls, outcome: StanceOutcome, stance_time: float, end_state: tuple[float, float, float, float],
        max_compression: float, min_height: float, stiffness: float, solution: Any = None,
    ) -> StanceResult:
        """The result of a stance whose terminal event left the mass at ``end_state = (x, y, vx, vy)`` (m, m/s).

        Why: both integrators (scipy's and the compiled one) derive the angle, force and vectors alike.
        """
        x, y, vx, vy = end_state
        return cls(outcome, stance_time, math.atan2(x, y), (vx, vy), (x, y), max_compression,
                   stiffness * max_compression, min_height, stiffness, solution)

    @property
    def is_liftoff(self) -> bool:
        """True when the stance ended in a forward liftoff."""
        return self.outcome is StanceOutcome.LIFTOFF


def simulate_stance(
    mass: float,
    leg_length: float,
    stiffness: float,
    touchdown_angle: float,
    forward_speed: float,
    vertical_speed: float,
    *,
    gravity: float = 9.81,
    dense_output: bool = False,
) -> StanceResult:
    """Integrate one exact SLIP stance from touchdown to its first terminal event.

    Args:
        mass: point mass m in kg, > 0.
        leg_length: leg rest length L0 in m, > 0.
        stiffness: leg spring stiffness k in N/m, > 0.
        touchdown_angle: theta0 in rad, in (0, pi/2); the leg touches down at ``-theta0``.
        forward_speed: u in m/s, > 0.
        vertical_speed: vy0 in m/s, <= 0 (negative = downward).
        gravity: m/s^2, >= 0.
        dense_output: keep the dense interpolant in ``result.solution.sol`` (for plotting).

    Returns:
        A :class:`StanceResult`; failures (fall, bounce-back, timeout) are reported in
        ``outcome``, never disguised as a liftoff.

    Raises:
        ValueError: naming a bad argument.
    """
    stiffness = positive_scalar("stiffness", stiffness, "N/m")
    mass, L0, theta0, u, vy0, g = scalar_touchdown(
        mass, leg_length, touchdown_angle, forward_speed, vertical_speed, gravity
    )
    omega_squared = stiffness / mass
    sin0, cos0 = math.sin(theta0), math.cos(theta0)

    def dynamics(_t: float, state: np.ndarray) -> list[float]:
        x, y, vx, vy = state
        spring = omega_squared * (L0 / math.hypot(x, y) - 1.0)
        return [vx, vy, spring * x, spring * y - g]

    def liftoff(_t: float, state: np.ndarray) -> float:
        return math.hypot(state[0], state[1]) - L0

    liftoff.terminal = True
    liftoff.direction = 1.0  # the leg is compressing at touchdown (vy0 <= 0, u > 0)

    def fall(_t: float, state: np.ndarray) -> float:
        return state[1] - FALL_HEIGHT_FRACTION * L0

    fall.terminal = True
    fall.direction = -1.0

    def touchdown_line(_t: float, state: np.ndarray) -> float:
        # Signed distance ahead of the touchdown leg line: zero when theta = -theta0.
        return state[0] * cos0 + state[1] * sin0

    touchdown_line.terminal = True
    touchdown_line.direction = -1.0

    def leg_rate(_t: float, state: np.ndarray) -> float:
        # l l' = x vx + y vy: crosses zero upwards at each maximum of compression.
        return state[0] * state[2] + state[1] * state[3]

    leg_rate.direction = 1.0

    def vertical_rate(_t: float, state: np.ndarray) -> float:
        return state[3]

    vertical_rate.direction = 1.0

    events: list[Any] = [liftoff, fall, leg_rate, vertical_rate]
    # When the mass already swings backwards at touchdown (|vy0| > u cot theta0) the line event would
    # fire at once; a backward stance is then caught at liftoff by its velocity instead.
    if u * cos0 + vy0 * sin0 > 0:
        events.append(touchdown_line)

    natural_half_period = math.pi / math.sqrt(omega_squared)
    free_fall_time = math.sqrt(2.0 * L0 / g) if g > 0 else math.inf
    time_cap = 20.0 * (natural_half_period + min(free_fall_time, L0 / u) + L0 / u)
    initial_state = [-L0 * sin0, L0 * cos0, u, vy0]
    solution = solve_ivp(
        dynamics,
        (0.0, time_cap),
        initial_state,
        method="DOP853",
        rtol=RTOL,
        atol=ATOL,
        events=events,
        dense_output=dense_output,
    )
    if solution.status == -1:
        raise RuntimeError(f"stance integration failed: {solution.message}")

    terminal_names = {0: StanceOutcome.LIFTOFF, 1: StanceOutcome.FALL, 4: StanceOutcome.BOUNCE_BACK}
    outcome, end_time, end_state = StanceOutcome.TIMEOUT, float(solution.t[-1]), solution.y[:, -1]
    for index, name in terminal_names.items():
        if index < len(solution.t_events) and solution.t_events[index].size:
            outcome, end_time, end_state = name, float(solution.t_events[index][0]), solution.y_events[index][0]
            break
    x_end, y_end, vx_end, vy_end = (float(v) for v in end_state)
    if outcome is StanceOutcome.LIFTOFF and vx_end < 0:
        outcome = StanceOutcome.BOUNCE_BACK

    compressed_states = solution.y_events[2]
    leg_lengths = [math.hypot(s[0], s[1]) for s in compressed_states] + [math.hypot(x_end, y_end)]
    max_compression = max(0.0, L0 - min(leg_lengths))
    heights = [float(s[1]) for s in solution.y_events[3]] + [initial_state[1], y_end]

    return StanceResult.at_end(outcome, end_time, (x_end, y_end, vx_end, vy_end), max_compression, min(heights),
                               stiffness, solution)


def stance_energy(mass: float, leg_length: float, stiffness: float, state: np.ndarray, *, gravity: float = 9.81):
    """Total mechanical energy in J (kinetic + spring + gravity) of stance state(s) ``[x, y, vx, vy]``.

    ``state`` may be one state of shape (4,) or a history of shape (4, n).
    """
    x, y, vx, vy = np.asarray(state, dtype=float)
    compression = leg_length - np.hypot(x, y)
    return 0.5 * mass * (vx**2 + vy**2) + 0.5 * stiffness * compression**2 + mass * gravity * y


def vertical_stiffness_of_stance(stance: StanceResult, leg_length: float) -> float:
    """McMahon and Cheng's vertical stiffness of a stance, ``K_vert = F_y,max / dy`` in N/m.

    ``F_y,max`` is the peak vertical ground reaction force (N), ``dy`` the drop of the mass from its
    touchdown height to the lowest point (m). Needs a stance simulated with ``dense_output=True``.
    """
    if stance.solution is None or getattr(stance.solution, "sol", None) is None:
        raise ValueError("stance must be simulated with dense_output=True to compute its vertical stiffness")
    times = np.linspace(0.0, stance.stance_time, 4001)
    x, y, _, _ = stance.solution.sol(times)
    leg = np.hypot(x, y)
    vertical_force = stance.stiffness * (leg_length - leg) * y / leg
    touchdown_height = float(stance.solution.y[1, 0])
    drop = touchdown_height - stance.min_height
    if drop <= 0:
        raise ValueError("the mass never drops below its touchdown height: vertical stiffness is undefined")
    return float(np.max(vertical_force) / drop)


class StiffnessCriterion(enum.StrEnum):
    """What the numerical stiffness must achieve."""

    #: The stance lasts the nominal ``Ts0 = 2 L0 sin(theta0) / u`` (the paper's criterion): ``K_time``.
    TIME = "time"
    #: The leg lifts off at ``+theta0`` (a symmetric stance): ``K_sym``.
    SYMMETRIC = "symmetric"


class NoStanceSolutionError(ValueError):
    """No stiffness gives a forward (liftoff) stance that meets the criterion."""


class StiffnessConvergenceError(RuntimeError):
    """The Newton search did not converge within its iteration budget."""


@dataclasses.dataclass(frozen=True)
class StiffnessSolution:
    """The result of :func:`numerical_stiffness`.

    Attributes:
        stiffness: the leg stiffness found, N/m.
        iterations: number of Newton (or safeguarding bisection) updates of ``k`` taken from the
            initial value; 0 when the initial value already meets the tolerance.
        stance: the :class:`StanceResult` at ``stiffness``.
        criterion: the criterion met (:class:`StiffnessCriterion`).
        initial_stiffness: the starting value, N/m.
        relative_residual: signed relative residual at the solution (see :func:`numerical_stiffness`).
        stance_evaluations: number of stance integrations spent (the derivative costs one each).
        bisections: how many of the ``iterations`` were safeguarding bisections rather than Newton steps.
    """

    stiffness: float
    iterations: int
    stance: StanceResult
    criterion: StiffnessCriterion
    initial_stiffness: float
    relative_residual: float
    stance_evaluations: int
    bisections: int


#: Relative step of the forward-difference derivative dr/dk.
_DERIVATIVE_STEP = 1e-6
#: Largest factor by which one update may change k while the bracket is still open on that side.
_MAX_STEP_FACTOR = 8.0
#: The search gives up outside this range of ``k / (m g / L0)`` (dimensionless stiffness).
_DIMENSIONLESS_STIFFNESS_RANGE = (1e-3, 1e9)
#: Stiffness values the search may handle: normal floats with room for its steps, N/m.
_NORMAL_RANGE = (1e-290, 1e290)


class StiffnessMethod(enum.StrEnum):
    """Which exact stance :func:`numerical_stiffness` searches around."""

    #: Fixed-step RK4 + located events and a secant search, compiled with numba (the default).
    COMPILED = "compiled"
    #: scipy ``solve_ivp`` (DOP853) + events and the paper's Newton search: the reference.
    SCIPY = "scipy"


#: Upper bound of ``max_iterations``: keeps every search bounded in time.
MAX_ITERATIONS_LIMIT = 1000


def stiffness_criterion(value: str) -> StiffnessCriterion:
    """``value`` as a :class:`StiffnessCriterion`, or a ``ValueError`` listing the choices (every solver's check)."""
    try:
        return StiffnessCriterion(value)
    except ValueError as exc:
        choices = ", ".join(repr(c.value) for c in StiffnessCriterion)
        raise ValueError(f"criterion must be one of {choices}, got {value!r}") from exc


def check_search_budget(rtol: float, max_iterations: int) -> None:
    """A ``ValueError`` unless ``rtol`` is a number in (0, 0.1) and ``max_iterations`` an int in [1, 1000].

    Why: the scalar and the batch search take the same budget, and must refuse it alike.
    """
    if isinstance(rtol, bool) or not (isinstance(rtol, (int, float)) and 0 < rtol < 0.1):
        raise ValueError(f"rtol must be a number in (0, 0.1), got {rtol!r}")
    if (
        isinstance(max_iterations, bool)
        or not isinstance(max_iterations, int)
        or not 1 <= max_iterations <= MAX_ITERATIONS_LIMIT
    ):
        raise ValueError(f"max_iterations must be an integer in [1, {MAX_ITERATIONS_LIMIT}], got {max_iterations!r}")


def numerical_stiffness(
    mass: float,
    leg_length: float,
    touchdown_angle: float,
    forward_speed: float,
    vertical_speed: float,
    *,
    gravity: float = 9.81,
    criterion: str = "time",
    initial: float | None = None,
    rtol: float = 1e-6,
    max_iterations: int = 100,
    method: str = "compiled",
) -> StiffnessSolution:
    """The stiffness (N/m) whose exact stance meets ``criterion``.

    The residual is relative: for ``criterion="time"`` it is ``(Ts(k) - Ts0) / Ts0`` with
    ``Ts0 = 2 L0 sin(theta0) / u`` (s); for ``"symmetric"`` it is ``(theta_liftoff(k) - theta0) / theta0``
    (rad). Both fall as k grows. The search is **converged** when a forward liftoff stance has
    ``|relative residual| <= rtol``.

    Every stance evaluated narrows a bracket ``[k_low, k_high]`` (a residual > 0, a fall or a timeout means
    k is too soft; a residual < 0 means too stiff; a bounce-back counts as too stiff when the spring
    throws the mass backwards, ``vx < 0``, and as too soft when the mass sinks back below the
    touchdown line still moving forward). ``method="compiled"`` (default) takes secant steps on ``log k``
    through the last two liftoff residuals (:mod:`slip_model.stance_compiled`); ``method="scipy"`` takes
    the paper's Newton steps with a forward-difference derivative (relative step 1e-6) around
    :func:`simulate_stance`. A step that leaves the bracket, or that cannot be taken (no liftoff to
    linearise at), is replaced by a geometric bisection of the bracket, or by a factor-8 expansion while
    the bracket is open on that side; so the search can never wander, and at most ``max_iterations``
    updates bound its time.

    Args:
        mass: point mass m in kg.
        leg_length: rest length L0 in m.
        touchdown_angle: theta0 in rad, in (0, pi/2).
        forward_speed: u in m/s, > 0.
        vertical_speed: vy0 in m/s, <= 0.
        gravity: m/s^2.
        criterion: ``"time"`` (``K_time``) or ``"symmetric"`` (``K_sym``).
        initial: starting stiffness in N/m (default: :func:`slip_model.stiffness.tmm_stiffness`, or
            HMM where TMM has no root).
        rtol: tolerance on the relative residual, in (0, 0.1).
        max_iterations: largest number of updates of k, in [1, 1000].
        method: ``"compiled"`` (default) or ``"scipy"`` (the reference integrator).

    Returns:
        A :class:`StiffnessSolution` (with ``method="compiled"``, ``stance.solution`` is None).

    Raises:
        ValueError: naming a bad argument (also when an argument is so extreme that no stiffness
            estimate is a finite normal float).
        NoStanceSolutionError: no stiffness gives a forward liftoff meeting the criterion (the
            bracket closed on a boundary between liftoff and another outcome without the residual
            changing sign, or k left the searched range); the message says which.
        StiffnessConvergenceError: ``max_iterations`` updates were not enough.
    """
    from slip_model.stiffness import hmm_stiffness, tmm_stiffness  # local: stiffness does not import stance

    criterion = stiffness_criterion(criterion)
    try:
        method = StiffnessMethod(method)
    except ValueError as exc:
        choices = ", ".join(repr(c.value) for c in StiffnessMethod)
        raise ValueError(f"method must be one of {choices}, got {method!r}") from exc
    mass, L0, theta0, u, vy0, g = scalar_touchdown(
        mass, leg_length, touchdown_angle, forward_speed, vertical_speed, gravity
    )
    check_search_budget(rtol, max_iterations)
    touchdown_args = {"mass": mass, "leg_length": L0, "touchdown_angle": theta0, "forward_speed": u,
                      "vertical_speed": vy0, "gravity": g}
    if initial is None:
        try:
            initial = float(tmm_stiffness(mass, L0, theta0, u, vy0, gravity=g))
        except ValueError:
            try:
                initial = float(hmm_stiffness(mass, L0, theta0, u, vy0, gravity=g))
            except ValueError as exc:
                raise ValueError(f"{exc} (no initial stiffness estimate for numerical_stiffness)") from exc
    else:
        initial = positive_scalar("initial", initial, "N/m")
    stiffness_scale = mass * max(g, 1.0) / L0
    if not (_NORMAL_RANGE[0] < stiffness_scale * _DIMENSIONLESS_STIFFNESS_RANGE[0]
            and stiffness_scale * _DIMENSIONLESS_STIFFNESS_RANGE[1] < _NORMAL_RANGE[1]):
        name = extreme_argument({k: touchdown_args[k] for k in ("mass", "leg_length", "gravity")})
        raise ValueError(
            f"{name}={touchdown_args[name]!r} is too extreme: the searched stiffness range "
            f"{stiffness_scale:.3g} * {_DIMENSIONLESS_STIFFNESS_RANGE} N/m leaves the normal float range"
        )
    if method is StiffnessMethod.COMPILED:
        return _compiled_search(criterion, mass, L0, theta0, u, vy0, g, initial, rtol, max_iterations)

    nominal_time = nominal_stance_time(L0, theta0, u)
    k_min, k_max = (f * stiffness_scale for f in _DIMENSIONLESS_STIFFNESS_RANGE)
    evaluations = 0

    def evaluate(k: float) -> tuple[StanceResult, float | None, bool]:
        """The stance at k, its relative residual (None unless liftoff), and whether k is too soft."""
        nonlocal evaluations
        evaluations += 1
        stance = simulate_stance(mass, L0, k, theta0, u, vy0, gravity=g)
        if stance.is_liftoff:
            if criterion is StiffnessCriterion.TIME:
                residual = (stance.stance_time - nominal_time) / nominal_time
            else:
                residual = (stance.liftoff_angle - theta0) / theta0
            return stance, residual, residual > 0
        if stance.outcome is StanceOutcome.BOUNCE_BACK:
            # Kicked backwards by the spring: too stiff; sinking back below the touchdown line: too soft.
            return stance, None, stance.liftoff_velocity[0] >= 0
        return stance, None, True

    k_low, k_high = 0.0, math.inf
    low_stance: StanceResult | None = None
    high_stance: StanceResult | None = None
    k = initial
    bisections = 0
    for iteration in range(max_iterations + 1):
        stance, residual, too_soft = evaluate(k)
        if residual is not None and abs(residual) <= rtol:
            return StiffnessSolution(k, iteration, stance, criterion, initial, residual, evaluations, bisections)
        if iteration == max_iterations:
            break
        if too_soft and k > k_low:
            k_low, low_stance = k, stance
        elif not too_soft and k < k_high:
            k_high, high_stance = k, stance
        if math.isfinite(k_high) and k_high - k_low <= 1e-10 * k_high:
            raise NoStanceSolutionError(_no_solution_message(criterion, k_low, k_high, low_stance, high_stance))

        newton_k = None
        if residual is not None:
            for probe_k in (k * (1 + _DERIVATIVE_STEP), k * (1 - _DERIVATIVE_STEP)):
                probe_stance, probe_residual, _ = evaluate(probe_k)
                if probe_residual is not None:
                    slope = (probe_residual - residual) / (probe_k - k)
                    if slope < 0:
                        newton_k = k - residual / slope
                    break
        if newton_k is not None and k_low < newton_k < k_high and k / _MAX_STEP_FACTOR <= newton_k:
            k = min(newton_k, k * _MAX_STEP_FACTOR)
        elif math.isfinite(k_high) and k_low > 0:
            k = math.sqrt(k_low * k_high)
            bisections += 1
        elif math.isinf(k_high):
            k = k_low * _MAX_STEP_FACTOR
            bisections += 1
        else:
            k = k_high / _MAX_STEP_FACTOR
            bisections += 1
        if not k_min <= k <= k_max:
            raise _left_the_range(criterion, k_min, k_max, k, u, theta0, vy0)
    raise _not_converged(criterion, rtol, max_iterations, k_low, k_high)


def _left_the_range(
    criterion: StiffnessCriterion, k_min: float, k_max: float, k: float, u: float, theta0: float, vy0: float
) -> NoStanceSolutionError:
    """The error of a search (either method) whose k (N/m) left the searched range ``[k_min, k_max]``."""
    return NoStanceSolutionError(
        f"no stiffness in [{k_min:.4g}, {k_max:.4g}] N/m gives a liftoff stance meeting the "
        f"{criterion.value!r} criterion (u={u} m/s, theta0={theta0} rad, vy0={vy0} m/s): "
        f"the search left that range at k={k:.4g} N/m"
    )


def _not_converged(
    criterion: StiffnessCriterion, rtol: float, max_iterations: int, k_low: float, k_high: float
) -> StiffnessConvergenceError:
    """The error of a search (either method) that spent its ``max_iterations`` updates; the bracket in N/m."""
    return StiffnessConvergenceError(
        f"numerical_stiffness ({criterion.value!r}) did not reach rtol={rtol} in {max_iterations} updates "
        f"(bracket [{k_low:.6g}, {k_high:.6g}] N/m)"
    )


def _no_solution_message(
    criterion: StiffnessCriterion,
    k_low: float,
    k_high: float,
    low_stance: StanceResult | None,
    high_stance: StanceResult | None,
) -> str:
    def describe(stance: StanceResult | None) -> str:
        if stance is None:
            return "not evaluated"
        if stance.is_liftoff:
            return (
                f"liftoff after {stance.stance_time:.6g} s at {math.degrees(stance.liftoff_angle):.4g} deg"
            )
        return f"{stance.outcome.value} after {stance.stance_time:.6g} s"

    if not any(st is not None and st.is_liftoff for st in (low_stance, high_stance)):
        return (
            f"no stiffness gives a forward liftoff stance at all (criterion {criterion.value!r}): near "
            f"k = {k_low:.6g} N/m the stance changes from ({describe(low_stance)}) to ({describe(high_stance)}); "
            "the mass cannot vault over the foot at this speed and touchdown angle"
        )
    return (
        f"no stiffness gives a liftoff stance meeting the {criterion.value!r} criterion: the residual does not change "
        f"sign across k = {k_low:.6g} .. {k_high:.6g} N/m, where the stance changes from "
        f"({describe(low_stance)}) to ({describe(high_stance)})"
    )


def _compiled_stance(mass: float, L0: float, k: float, theta0: float, u: float, vy0: float, g: float) -> StanceResult:
    outcome, t, x, y, vx, vy, min_leg, min_y = stance_compiled.stance_kernel(k / mass, L0, theta0, u, vy0, g)
    compression = max(0.0, L0 - min_leg)
    return StanceResult.at_end(list(StanceOutcome)[outcome], t, (x, y, vx, vy), compression, min_y, k)


def _compiled_search(
    criterion: StiffnessCriterion, mass: float, L0: float, theta0: float, u: float, vy0: float, g: float,
    initial: float, rtol: float, max_iterations: int,
) -> StiffnessSolution:
    code = stance_compiled.TIME if criterion is StiffnessCriterion.TIME else stance_compiled.SYMMETRIC
    status, w, iterations, evaluations, bisections, residual, w_low, w_high = stance_compiled.solve_kernel(
        code, initial / mass, L0, theta0, u, vy0, g, rtol, max_iterations
    )
    k = w * mass
    if status == stance_compiled.CONVERGED:
        stance = _compiled_stance(mass, L0, k, theta0, u, vy0, g)
        return StiffnessSolution(k, iterations, stance, criterion, initial, residual, evaluations, bisections)
    k_low, k_high = w_low * mass, w_high * mass
    if status == stance_compiled.NO_SOLUTION:
        low = _compiled_stance(mass, L0, k_low, theta0, u, vy0, g) if k_low > 0 else None
        high = _compiled_stance(mass, L0, k_high, theta0, u, vy0, g) if math.isfinite(k_high) else None
        raise NoStanceSolutionError(_no_solution_message(criterion, k_low, k_high, low, high))
    if status == stance_compiled.OUT_OF_RANGE:
        k_min, k_max = (f * mass * max(g, 1.0) / L0 for f in _DIMENSIONLESS_STIFFNESS_RANGE)
        raise _left_the_range(criterion, k_min, k_max, k, u, theta0, vy0)
    raise _not_converged(criterion, rtol, max_iterations, k_low, k_high)
