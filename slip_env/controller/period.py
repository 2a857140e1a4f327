"""The law of every control period: the stance's or the flight's, and the hip torque held to its limit."""

from __future__ import annotations

from numba import njit

from slip_env.controller.flight import flight_torque_n_m
from slip_env.controller.numerics import drop_stale_law_cache, py_max, py_min
from slip_env.controller.records import COMPRESSION, REBOUND
from slip_env.controller.stance import stance_torque_n_m
from slip_env.mujoco_native import MujocoViews


@njit(cache=True)
def update(p, c, v: MujocoViews, phase: int, time_s: float) -> None:
    """Run the laws of ``phase`` (:func:`~slip_env.controller.stance.stance_torque_n_m` or
    :func:`~slip_env.controller.flight.flight_torque_n_m`) and write the hip torque, clipped to the limit they
    give. ``time_s``: the clock (MuJoCo's), s."""
    if phase in (COMPRESSION, REBOUND):
        torque, limit = stance_torque_n_m(p, c, v, phase)
    else:
        torque, limit = flight_torque_n_m(p, c, v, phase, time_s)
    v.ctrl[p.hip_actuator] = py_min(py_max(torque, -limit), limit)


drop_stale_law_cache(globals())
