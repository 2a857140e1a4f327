"""The hop's events as the controller meets them: an episode's start, the apex, the touchdown, the maximum
compression and the liftoff (the hop loop, :mod:`slip_env.hop_kernel`, finds them)."""

from __future__ import annotations

import math

from numba import njit

from slip_env.controller.actuators import push_work_j, set_leg_force, set_leg_servo, set_thrust
from slip_env.controller.apex_laws import apex_law_energy_j, book_liftoff_miss, push_for_now
from slip_env.controller.flight import on_footfall
from slip_env.controller.kinematics import LOADED_COMPRESSION_M, foot_height_m, leg_spring_energy_j
from slip_env.controller.numerics import drop_stale_law_cache, py_max, squared
from slip_env.controller.records import INITIAL_STATE
from slip_env.mujoco_native import MujocoViews


def reset(p, c, v: MujocoViews) -> None:
    """Start an episode: every field of the state ``c`` at its initial value (``INITIAL_STATE``), with the
    model's spring, the flight servo holding the leg at rest length and no hip torque."""
    initial = INITIAL_STATE[0]
    for name in initial.dtype.names:
        c[name] = initial[name]
    c["stiffness_n_per_m"] = v.jnt_stiffness[p["leg_joint"]]
    set_leg_servo(p, c, v, 0.0, 0.0, 0.0)
    v.ctrl[p["hip_actuator"]] = 0.0


@njit(cache=True)
def on_apex(p, c, v: MujocoViews, stiffness_n_per_m: float, touchdown_angle_rad: float) -> None:
    """Start a hop: set the spring, aim the leg at ``-touchdown_angle_rad``, keep it retracted."""
    c.stiffness_n_per_m = stiffness_n_per_m
    v.jnt_stiffness[p.leg_joint] = stiffness_n_per_m
    c.swing_target_rad = -touchdown_angle_rad
    # The leg hangs retracted at the apex, its spring compressed by the servo that will let it
    # out again before touchdown: that spring energy is not the hop's to keep.
    c.energy_apex_j = apex_law_energy_j(p, v) - leg_spring_energy_j(p, c, v)
    # The centre of mass's forward speed (valid after ballistic_energy_j) for the predicted law.
    c.apex_speed_m_per_s = v.subtree_linvel[0, 0] if p.apex_law_predicted else v.qvel[p.dof_x]
    # Stay retracted: the servo extends the leg leg_extension_lead_s before touchdown (flight_torque_n_m).
    set_leg_servo(p, c, v, p.leg_retraction_m, 0.0, 0.0)
    c.leg_retracted = True
    c.landing_window_s = math.nan
    c.landing_released = False
    c.touchdown_ahead = False
    c.late_since_s = math.nan


@njit(cache=True)
def on_touchdown(p, c, v: MujocoViews, apex_height_error_m: float) -> None:
    """Let the leg go: spring and damping only until maximum compression, plus the brake.

    ``apex_height_error_m`` = target - height of this hop's starting apex. A push can only add
    energy in the rebound, so an apex that came out too high (a braking stance turns forward
    energy into height) is corrected here: the same push, made while the leg compresses,
    removes ``thrust_height_gain * M g * excess`` (:func:`~slip_env.controller.stance.update_brake`).
    """
    # A SLIP leg's spring only pushes: a foot that lands with the leg still a few mm beyond rest
    # length (the landing's timing error) would be pulled off the floor by k * extension, a few
    # hundred N at the stiffest legs, so the spring holds off until the leg is back at rest length.
    footfall_m = foot_height_m(p, v)
    on_footfall(p, c, footfall_m)
    c.landing_height_error_m = apex_height_error_m
    if p.apex_law_predicted:
        # The apex to reach is over this floor, not the last one: a landing on a floor higher by the rise
        # needs the energy of an apex higher by as much (read from the foot, as a blind robot reads it).
        c.landing_height_error_m += footfall_m - c.last_footfall_m
    c.last_footfall_m = footfall_m
    c.spring_slack = v.qpos[p.qpos_leg] < 0.0
    set_leg_force(p, c, v, 0.0)
    c.thrust_force_n = 0.0
    c.thrust_on = False
    c.brake_work_j = py_max(-p.thrust_height_gain * p.total_weight_n * c.landing_height_error_m, 0.0)
    c.last_brake_compression_m = v.qpos[p.qpos_leg]


@njit(cache=True)
def on_max_compression(p, c, v: MujocoViews) -> None:
    """Start the thrust, aimed at the apex height error :func:`on_touchdown` booked for this landing."""
    c.energy_max_compression_j = apex_law_energy_j(p, v)
    c.compression_at_max_m = py_max(v.qpos[p.qpos_leg], LOADED_COMPRESSION_M)
    # The target apex energy without its forward kinetic part, which follows vx during the push.
    c.energy_target_base_j = (
        c.energy_apex_j
        + p.thrust_height_gain * p.total_weight_n * c.landing_height_error_m
        - 0.5 * p.total_mass_kg * squared(p, c.apex_speed_m_per_s)
    )
    c.thrust_work_j = 0.0
    c.last_thrust_compression_m = c.compression_at_max_m
    c.thrust_force_n = push_for_now(p, c, v, c.energy_max_compression_j)
    set_thrust(p, c, v, True)


@njit(cache=True)
def on_liftoff(p, c, v: MujocoViews, liftoff_compression_m: float, liftoff_energy_j: float) -> None:
    """Measure the rebound loss for the next hop, then retract the leg for the swing."""
    thrust_work_j = c.thrust_work_j + push_work_j(c.thrust_force_n, c.last_thrust_compression_m, liftoff_compression_m)
    c.rebound_loss_j = py_max(c.energy_max_compression_j + thrust_work_j - liftoff_energy_j, 0.0)
    if p.apex_law_predicted:
        book_liftoff_miss(p, c, v, liftoff_energy_j)
    c.thrust_on = False
    c.spring_slack = False
    set_leg_servo(p, c, v, p.leg_retraction_m, 0.0, 0.0)
    c.leg_retracted = True


drop_stale_law_cache(globals())
