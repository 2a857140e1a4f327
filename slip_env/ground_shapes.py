"""Scripted grounds as ``SlipHopper-v0``'s ``ground_heights_m`` reset option: a curb and a staircase.

Element ``i`` of a scripted ground is the floor height (m, about the nominal floor) under landing ``i + 1``
and the last element holds after the sequence ends (:class:`slip_env.hopper.SlipHopperEnv`, Starting
State). Why one home: the robustness job tests the same curbs and stairs that a robust learner trains on
(:mod:`agents.randomization`), so the two must build them alike. A module of its own beside the env (the
env itself is unchanged): it only writes the reset option the env already takes.
"""

from __future__ import annotations

import math

#: Steps of a staircase each way (up, then down again).
STAIR_STEPS = 5
#: The largest floor height a scripted ground may hold (m): the env's bound on ``ground_heights_m``.
MAX_SCRIPTED_HEIGHT_M = 0.3


def _checked(name: str, value: float, high: float) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise ValueError(f"{name} must be a finite number, got {value!r}")
    if abs(value) > high:
        raise ValueError(f"{name} must be within +-{high:g} m, got {value!r}")
    return float(value)


def _checked_hop(step_hop: int) -> int:
    if isinstance(step_hop, bool) or not isinstance(step_hop, int) or step_hop < 0:
        raise ValueError(f"step_hop must be an integer >= 0, got {step_hop!r}")
    return step_hop


def curb(step_hop: int, height_m: float) -> tuple[float, ...]:
    """The nominal floor under the first ``step_hop`` landings, then a persistent step to ``height_m``
    (m; > 0 up, < 0 down) from landing ``step_hop + 1`` on.

    Raises ValueError naming ``step_hop`` (an integer >= 0) or ``height_m`` (finite, within +-0.3 m).
    """
    height_m = _checked("height_m", height_m, MAX_SCRIPTED_HEIGHT_M)
    return (*(0.0,) * _checked_hop(step_hop), height_m)


def staircase(step_hop: int, rise_m: float, steps: int = STAIR_STEPS) -> tuple[float, ...]:
    """The nominal floor under the first ``step_hop`` landings, then ``steps`` steps up of ``rise_m`` (m) each,
    the same steps down again and the nominal floor after them.

    Raises ValueError naming ``step_hop``, ``steps`` (an integer >= 1) or ``rise_m`` (its top,
    ``steps * rise_m``, within +-0.3 m).
    """
    if isinstance(steps, bool) or not isinstance(steps, int) or steps < 1:
        raise ValueError(f"steps must be an integer >= 1, got {steps!r}")
    if isinstance(rise_m, bool) or not isinstance(rise_m, int | float) or not math.isfinite(rise_m):
        raise ValueError(f"rise_m must be a finite number, got {rise_m!r}")
    _checked("steps * rise_m", steps * float(rise_m), MAX_SCRIPTED_HEIGHT_M)
    up = tuple(float(rise_m) * k for k in range(1, steps + 1))
    return (*(0.0,) * _checked_hop(step_hop), *up, *reversed(up[:-1]), 0.0)
