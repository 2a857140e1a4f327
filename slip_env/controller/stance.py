"""The stance laws of a control period: the brake in the compression and the push in the rebound along the
leg (:mod:`~slip_env.controller.apex_laws`), and the hip's attitude law with its friction limit and the
traction override."""

from __future__ import annotations

import math

from numba import njit

from slip_env.controller.actuators import push_work_j, set_leg_force
from slip_env.controller.apex_laws import apex_law_energy_j, push_for_now
from slip_env.controller.kinematics import leg_angle_rad, leg_force_n, leg_inertia_kg_m2
from slip_env.controller.numerics import drop_stale_law_cache, py_max, py_min
from slip_env.controller.records import COMPRESSION, REBOUND
from slip_env.mujoco_native import MujocoViews, mj_subtree_vel

#: The attitude law's hip torque uses at most this fraction of the friction the cone allows (a 20 % margin).
FRICTION_CONE_USE = 0.8
#: The brake's work still to do is spread over at least this much compression still expected (m).
BRAKE_COMPRESSION_LEFT_MIN_M = 0.01


@njit(cache=True)
def friction_torque_limit_n_m(p, c, v: MujocoViews, leg_angle_rad: float) -> float:
    """Largest stance hip torque that keeps the ground force inside the friction cone, N m.

    A hip torque ``tau`` adds a force ``tau / l`` across the leg to the force ``F`` along it; the
    ground force then leans ``atan(tau / (F l))`` off the leg axis, which itself leans
    ``|theta|`` off the vertical. Keeping the sum under ``atan(mu)`` with the margin of
    :data:`FRICTION_CONE_USE`: ``tau <= 0.8 tan(atan(mu) - |theta|) F l``.
    """
    compression = v.qpos[p.qpos_leg]
    leg_force = leg_force_n(p, c, v)
    spare_angle = p.friction_angle_rad - abs(leg_angle_rad)
    if leg_force <= 0.0 or spare_angle <= 0.0:
        return 0.0
    return FRICTION_CONE_USE * math.tan(spare_angle) * leg_force * (p.leg_rest_length_m - compression)


@njit(cache=True)
def traction_torque_n_m(p, c, v: MujocoViews, leg_angle_rad: float) -> float:
    """Stance hip torque (N m) that turns the ground force back inside the friction cone.

    For a compressing leg leaning ``|theta|`` at or beyond the friction angle (an early touchdown on a bump
    lands flatter than planned) the spring's own force would drag the foot along the floor. A hip torque
    ``tau`` adds ``tau / l`` across the leg, and the ground force leans ``theta + atan(tau / (F l))``
    off the vertical; this is the torque that leans it ``traction_margin_rad`` inside the cone (the sign
    opposite to ``theta``). :func:`stance_torque_n_m` calls it only in the compression of a leg whose foot is
    ahead of the hip, never for a leg inside the cone, so the hops of a landing at the commanded angle are those
    of the attitude law alone. A push-off beyond the cone, and a landing with the foot behind the hip (a
    robot already falling over), are left to that law: turned there, the force pitched the body over or
    slid the foot. Why the margin is 0.2 rad: docs/notebook.md.
    """
    compression = v.qpos[p.qpos_leg]
    leg_force = leg_force_n(p, c, v)
    if leg_force <= 0.0:
        return 0.0
    turn = abs(leg_angle_rad) - p.friction_angle_rad + p.traction_margin_rad
    magnitude = math.tan(turn) * leg_force * (p.leg_rest_length_m - compression)
    return -magnitude if leg_angle_rad > 0.0 else magnitude


@njit(cache=True)
def attitude_torque_n_m(p, v: MujocoViews, leg_angle_rad: float) -> float:
    """The stance attitude law (N m): ``Kp (pitch - pitch_0) + Kd H / I_body``, ``pitch_0 = -(I_leg / I_body) phi``
    the body's counter-rotation to the leg's sweep and ``H`` the hopper's angular momentum about its centre of
    mass, so that the body is level on average over the hop (docs/design.md, "Stance: attitude")."""
    pitch = v.qpos[p.qpos_pitch]
    leg_inertia = leg_inertia_kg_m2(p, v.qpos[p.qpos_leg])
    mj_subtree_vel(v.model_address, v.data_address)
    momentum = v.subtree_angmom[p.torso_body, 1]
    return p.pitch_kp_n_m_per_rad * (pitch + leg_inertia * p.inverse_body_inertia_per_kg_m2 * leg_angle_rad) + (
        p.pitch_kd_n_m_s_per_rad * p.inverse_body_inertia_per_kg_m2 * momentum
    )


@njit(cache=True)
def update_brake(p, c, v: MujocoViews) -> None:
    """Compression, every control period: push against the compression to take out ``brake_work_j``.

    The remaining work is spread over the compression still expected (that of the previous
    stance, at least :data:`BRAKE_COMPRESSION_LEFT_MIN_M`), so the push is done by maximum compression.
    """
    compression = v.qpos[p.qpos_leg]
    c.brake_work_j -= c.thrust_force_n * py_max(compression - c.last_brake_compression_m, 0.0)
    c.last_brake_compression_m = compression
    expected = py_max(c.compression_at_max_m - compression, BRAKE_COMPRESSION_LEFT_MIN_M)
    c.thrust_force_n = py_min(py_max(c.brake_work_j, 0.0) / expected, p.thrust_max_n)
    set_leg_force(p, c, v, c.thrust_force_n)


@njit(cache=True)
def update_thrust(p, c, v: MujocoViews) -> None:
    """Rebound, every control period: book the work done so far and re-aim the push."""
    compression = v.qpos[p.qpos_leg]
    c.thrust_work_j += push_work_j(c.thrust_force_n, c.last_thrust_compression_m, compression)
    c.last_thrust_compression_m = compression
    c.thrust_force_n = push_for_now(p, c, v, apex_law_energy_j(p, v))
    set_leg_force(p, c, v, c.thrust_force_n)


@njit(cache=True)
def stance_torque_n_m(p, c, v: MujocoViews, phase: int) -> tuple[float, float]:
    """The stance's law of a control period: the push or the brake along the leg, then the hip's torque and its
    limit (N m): the attitude law within the friction limit, or, for a compressing leg whose foot is ahead of
    the hip beyond the friction angle, the traction torque (:func:`traction_torque_n_m`)."""
    if phase == REBOUND and c.thrust_on:
        update_thrust(p, c, v)
    elif phase == COMPRESSION and c.brake_work_j > 0.0:
        update_brake(p, c, v)
    leg_angle = leg_angle_rad(p, v.qpos)
    torque = attitude_torque_n_m(p, v, leg_angle)
    limit = py_min(p.pitch_torque_max_n_m, friction_torque_limit_n_m(p, c, v, leg_angle))
    if phase == COMPRESSION and -leg_angle >= p.friction_angle_rad:
        torque = traction_torque_n_m(p, c, v, leg_angle)
        limit = p.pitch_torque_max_n_m
    return torque, limit


drop_stale_law_cache(globals())
