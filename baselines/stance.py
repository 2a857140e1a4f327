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

:func:`numerical_stiffness` finds the stiffness that meets a stance criterion by a safeguarded Newton search
around this integrator (the paper's Figure 3).
"""

from __future__ import annotations

import dataclasses
import enum
import math
from typing import Any

import numpy as np
from scipy.integrate import solve_ivp

from baselines.touchdown import validate_touchdown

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

    @property
    def is_liftoff(self) -> bool:
        """True when the stance ended in a forward liftoff."""
        return self.outcome is StanceOutcome.LIFTOFF


def _validate_stiffness(stiffness: float) -> float:
    try:
        value = float(stiffness)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"stiffness must be a real number in N/m, got {stiffness!r}") from exc
    if not math.isfinite(value) or value <= 0:
        raise ValueError(f"stiffness must be finite and > 0 N/m, got {stiffness!r}")
    return value


def _scalar_touchdown(
    mass: float, leg_length: float, touchdown_angle: float, forward_speed: float, vertical_speed: float, gravity: float
) -> tuple[float, float, float, float, float, float]:
    td = validate_touchdown(mass, leg_length, touchdown_angle, forward_speed, vertical_speed, gravity)
    for name, value in zip(td._fields, td, strict=True):
        if value.ndim != 0:
            raise ValueError(f"{name} must be a scalar for a single stance, got shape {value.shape}")
    return tuple(float(v) for v in td)  # type: ignore[return-value]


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
    stiffness = _validate_stiffness(stiffness)
    mass, L0, theta0, u, vy0, g = _scalar_touchdown(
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

    return StanceResult(
        outcome=outcome,
        stance_time=end_time,
        liftoff_angle=math.atan2(x_end, y_end),
        liftoff_velocity=(vx_end, vy_end),
        liftoff_position=(x_end, y_end),
        max_compression=max_compression,
        peak_leg_force=stiffness * max_compression,
        min_height=min(heights),
        stiffness=stiffness,
        solution=solution,
    )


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
