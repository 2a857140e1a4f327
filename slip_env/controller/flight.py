"""The flight laws: the floor estimate from the footfalls, the predicted touchdown, the swing that lands the
leg at the commanded angle, the soft landing and the late landing (docs/design.md, "The in-hop controller")."""

from __future__ import annotations

import math

from numba import njit

from slip_env.controller.actuators import set_leg_force, set_leg_servo
from slip_env.controller.kinematics import foot_height_m, leg_angle_rad, leg_inertia_kg_m2, leg_rate_rad_per_s
from slip_env.controller.numerics import drop_stale_law_cache, py_max, py_min, squared
from slip_env.controller.records import DESCENT
from slip_env.mujoco_native import MujocoViews

#: The swing's retraction rate is planned for a touchdown at most this far ahead (s): in the ascent the time
#: to touchdown is unknown (inf), and the rate a fall of this long ends in is past any hop's.
SWING_RATE_HORIZON_MAX_S = 1.0
#: The swing's last cubic plan reaches at least this far ahead, in control periods: a shorter horizon would
#: divide the angle still to go by almost nothing and whip the leg.
SWING_LAST_PLAN_PERIODS = 0.25
#: Time constant of the late swing's rate servo, in control periods (its torque is held for one period).
LATE_SWING_TIME_CONSTANT_PERIODS = 2.0
#: The soft landing's extension over rest length, at most ``4/27 c tau0``, is kept within this fraction of the
#: joint's extension range (``leg_extension_max_m``): a margin for the servo's tracking error.
LANDING_EXTENSION_RANGE_FRACTION = 0.8


@njit(cache=True)
def on_footfall(p, c, foot_height_at_touchdown_m: float) -> None:
    """Learn the floor from a touchdown: the foot's height there becomes the estimate the next landing
    is planned on, when it differs from the present one by more than ``ground_estimate_deadband_m``.

    The last footfall, not an average: a curb is learnt at the first footfall on it, which measured
    better over curbs, bumps and rolling ground than the median of three (docs/design.md, "Ground it
    cannot see"). The deadband keeps the estimate still on a flat floor, where a footfall reads the
    contact's fraction of a millimetre of penetration.
    """
    if abs(foot_height_at_touchdown_m - c.ground_estimate_m) > p.ground_estimate_deadband_m:
        c.ground_estimate_m = foot_height_at_touchdown_m


@njit(cache=True)
def time_to_touchdown_s(p, c, v: MujocoViews, touchdown_leg_angle_rad: float) -> float:
    """Ballistic time (s) until a rest-length leg at this angle reaches the estimated floor
    (``c.ground_estimate_m``, :func:`on_footfall`); 0 once that instant has passed.

    Predicted on the hopper's centre of mass, which internal forces (the swing, the landing
    servo pushing the body down as it pulls the shank up) cannot deflect, unlike the hip: the
    touchdown is when it falls to where it sits with the leg at rest length at this angle.
    """
    qpos, qvel = v.qpos, v.qvel
    angle = leg_angle_rad(p, qpos)
    rate = leg_rate_rad_per_s(p, qvel)
    compression, compression_rate = qpos[p.qpos_leg], qvel[p.dof_leg]
    thigh_com, shank_com = p.thigh_com_m, p.shank_com_m - compression
    mass_ratio = p.segment_mass_ratio
    cos_angle, sin_angle = math.cos(angle), math.sin(angle)
    com_z = qpos[p.qpos_z] - mass_ratio * (thigh_com + shank_com) * cos_angle
    com_vz = qvel[p.dof_z] + mass_ratio * ((thigh_com + shank_com) * sin_angle * rate + compression_rate * cos_angle)
    cos_touchdown = math.cos(touchdown_leg_angle_rad)
    hip_at_touchdown = p.pivot_length_m * cos_touchdown + p.foot_radius_m + c.ground_estimate_m
    com_at_touchdown = hip_at_touchdown - mass_ratio * (thigh_com + p.shank_com_m) * cos_touchdown
    drop = com_z - com_at_touchdown
    g = p.gravity_m_per_s2
    return py_max((com_vz + math.sqrt(py_max(com_vz * com_vz + 2.0 * g * drop, 0.0))) / g, 0.0)


@njit(cache=True)
def landing_rates(p, v: MujocoViews, touchdown_leg_angle_rad: float, time_to_touchdown: float) -> tuple[float, float]:
    """Leg rotation rate (rad/s, + = backwards) and shortening rate (m/s) that land the foot at rest.

    With the hip's ballistic velocity ``(vx, vz)`` at the predicted touchdown and the leg at
    ``theta`` ahead of the vertical, the foot is still when the leg rotates back at
    ``(vx cos theta + vz sin theta) / l`` and shortens at ``vx sin theta - vz cos theta`` (the speed
    at which the hip closes on the landing point): a massless SLIP leg lands like that, and a 0.75 kg
    shank landing otherwise hits the floor at metres per second and bounces off it. Scaled by
    ``retraction_speed_ratio`` and ``landing_speed_ratio``; both >= 0.
    """
    vx = v.qvel[p.dof_x]
    vz = v.qvel[p.dof_z] - p.gravity_m_per_s2 * time_to_touchdown
    theta = -touchdown_leg_angle_rad
    rotation = (vx * math.cos(theta) + vz * math.sin(theta)) / p.pivot_length_m
    shortening = vx * math.sin(theta) - vz * math.cos(theta)
    return (
        py_max(p.retraction_speed_ratio * rotation, 0.0),
        py_max(p.landing_speed_ratio * shortening, 0.0),
    )


@njit(cache=True)
def retraction_offset_rad(p, retraction_rate_rad_per_s: float) -> float:
    """How far ahead of the touchdown angle the leg waits before it retracts, rad.

    Half the angle swept at the retraction rate in ``retraction_time_s`` (a constant-acceleration
    run-up from rest), capped at ``retraction_offset_max_rad``.
    """
    run_up_angle = 0.5 * retraction_rate_rad_per_s * p.retraction_time_s
    return py_min(run_up_angle, p.retraction_offset_max_rad)


@njit(cache=True)
def swing_torque_n_m(
    p, v: MujocoViews, touchdown_leg_angle_rad: float, leg_angle_rad: float, leg_rate_rad_per_s: float,
    time_to_touchdown: float, late_s: float,
) -> float:
    """Flight hip torque (N m) that lands the leg at ``touchdown_leg_angle_rad`` rotating back.

    The leg waits ahead of the touchdown angle by :func:`retraction_offset_rad` (a PD hold); once
    the predicted time to touchdown is shorter than the run-up ``2 offset / rate`` it follows a
    cubic from its present angle and rate to the touchdown angle and the retraction rate at the
    predicted touchdown time, re-planned every control period (so the arrival is at the predicted
    touchdown whatever the servo lagged before), with the cubic's acceleration as a feedforward
    torque through the leg's inertia about the hip.

    ``late_s``: how long ago the predicted touchdown passed with the foot still in the air (0 = not
    passed, or just now). Once it has passed the ground is lower than planned, and the cubic, whose
    horizon is then a fraction of a period, would whip the leg back to the commanded angle; instead a
    rate servo holds the leg's rotation at ``retraction_late_speed_ratio`` times the rate that stills
    the foot (0, the default: the leg brakes to rest, a few degrees past the commanded angle; above 0 it retracts on
    and a later touchdown lands steeper). Why 0: docs/design.md, "Ground it cannot see".
    """
    if late_s > 0.0:
        rate = p.retraction_late_speed_ratio * landing_rates(p, v, touchdown_leg_angle_rad, 0.0)[0]
        time_constant_s = LATE_SWING_TIME_CONSTANT_PERIODS * p.control_period_s
        return leg_inertia_kg_m2(p, v.qpos[p.qpos_leg]) * (rate - leg_rate_rad_per_s) / time_constant_s
    rate = landing_rates(p, v, touchdown_leg_angle_rad, py_min(time_to_touchdown, SWING_RATE_HORIZON_MAX_S))[0]
    offset = retraction_offset_rad(p, rate)
    run_up_s = 2.0 * offset / rate if rate > 0.0 else 0.0
    last_plan_s = SWING_LAST_PLAN_PERIODS * p.control_period_s
    if time_to_touchdown > py_max(run_up_s, last_plan_s):
        hold = touchdown_leg_angle_rad - offset
        return p.swing_kp_n_m_per_rad * (hold - leg_angle_rad) - p.swing_kd_n_m_s_per_rad * leg_rate_rad_per_s
    horizon = py_max(time_to_touchdown, last_plan_s)
    gap = touchdown_leg_angle_rad - leg_angle_rad
    # Cubic Hermite from (angle, rate) now to (touchdown angle, retraction rate) after `horizon`.
    acceleration = 2.0 * (3.0 * gap - (2.0 * leg_rate_rad_per_s + rate) * horizon) / squared(p, horizon)
    return leg_inertia_kg_m2(p, v.qpos[p.qpos_leg]) * acceleration


@njit(cache=True)
def update_landing(p, c, v: MujocoViews, touchdown_leg_angle_rad: float, time_to_touchdown: float, leg_rate: float):
    """Flight before touchdown: the leg passes rest length at touchdown already shortening.

    A massless SLIP leg lands without impact; this leg's 0.75 kg shank, swung back to zero ground
    speed, would hit the floor at metres per second and bounce off it for milliseconds. The foot
    is at rest at touchdown when, besides the swing's retraction rate, the leg shortens at the
    speed ``c`` at which the hip closes on the landing point (:func:`landing_rates`). So in the
    last ``tau0`` before the predicted touchdown the leg's extension over rest length follows
    ``c tau (tau0 - tau)^2 / tau0^2`` (``tau`` the time left): zero with zero rate at the window's
    start, zero with rate ``c`` at touchdown, at most ``4/27 c tau0``, which ``tau0`` keeps within
    :data:`LANDING_EXTENSION_RANGE_FRACTION` of the joint's extension range (``tau0`` at most
    ``landing_window_s``). The feedforward holds the shank's acceleration and the centrifugal pull of
    the swinging leg (``m omega^2 r``).
    """
    centrifugal_n = p.segment_mass_kg * leg_rate * leg_rate * p.shank_com_m
    qpos = v.qpos
    foot_height = foot_height_m(p, v) - c.ground_estimate_m
    if not math.isnan(c.landing_window_s) and (c.landing_released or foot_height < p.landing_release_height_m):
        # Let go just above the floor: a servo still pulling the shank up in the contact step
        # would throw the foot back off the floor. Once let go, for good until touchdown: where the
        # ground is lower than the controller assumes (an unseen drop), a servo that took the shank
        # back each time the foot passed the release height would hold the foot hovering there.
        c.landing_released = True
        set_leg_force(p, c, v, 0.0)
        return
    shortening = landing_rates(p, v, touchdown_leg_angle_rad, time_to_touchdown)[1]
    tau = time_to_touchdown
    if math.isnan(c.landing_window_s):
        if shortening <= 0.0:
            set_leg_servo(p, c, v, 0.0, 0.0, centrifugal_n)
            return
        window = py_min(
            p.landing_window_s, 27.0 * LANDING_EXTENSION_RANGE_FRACTION * p.leg_extension_max_m / (4.0 * shortening)
        )
        if tau > window:
            set_leg_servo(p, c, v, 0.0, 0.0, centrifugal_n)
            return
        c.landing_window_s = window
    window = c.landing_window_s
    if tau <= 0.0:
        # Late (the foot is still above the floor at the predicted instant): keep shortening a
        # little slower than the hip closes in, so the foot comes down gently instead of hovering.
        set_leg_servo(p, c, v, qpos[p.qpos_leg], p.landing_late_speed_ratio * shortening, centrifugal_n)
        return
    tau = py_min(tau, window)
    window_squared = squared(p, window)
    extension = shortening * tau * squared(p, window - tau) / window_squared
    extension_slope = shortening * (window_squared - 4.0 * tau * window + 3.0 * tau * tau) / window_squared
    extension_curvature = shortening * (6.0 * tau - 4.0 * window) / window_squared
    # compression q = -extension; d/dt = -d/dtau.
    set_leg_servo(p, c, v, -extension, extension_slope, -p.segment_mass_kg * extension_curvature + centrifugal_n)


@njit(cache=True)
def lateness_s(c, time_to_touchdown: float, time_s: float) -> float:
    """How long (s) the predicted touchdown has passed with the foot still in the air (0 = not passed), and
    when it passed (``c.late_since_s``) written down.

    Late only once a touchdown predicted ahead has not come: a descent that starts below the planned
    touchdown height (a low apex) is not a lower floor, and its leg still swings to the command.
    """
    if time_to_touchdown > 0.0:
        c.touchdown_ahead = True
        c.late_since_s = math.nan
    elif c.touchdown_ahead:
        if math.isnan(c.late_since_s):
            c.late_since_s = time_s
        return time_s - c.late_since_s
    return 0.0


@njit(cache=True)
def flight_torque_n_m(p, c, v: MujocoViews, phase: int, time_s: float) -> tuple[float, float]:
    """The flight's law of a control period: in the descent the landing's lateness, the leg's extension when
    due and the soft landing; in both flight phases the swing. Returns the hip torque and its limit (N m)."""
    leg_angle = leg_angle_rad(p, v.qpos)
    leg_rate = leg_rate_rad_per_s(p, v.qvel)
    target = c.swing_target_rad
    late_s = 0.0
    if phase == DESCENT:
        time_to_touchdown = time_to_touchdown_s(p, c, v, target)
        late_s = lateness_s(c, time_to_touchdown, time_s)
        if c.leg_retracted and time_to_touchdown < p.leg_extension_lead_s:
            c.leg_retracted = False
        if not c.leg_retracted:
            update_landing(p, c, v, target, time_to_touchdown, leg_rate)
    else:
        time_to_touchdown = math.inf
    return swing_torque_n_m(p, v, target, leg_angle, leg_rate, time_to_touchdown, late_s), p.swing_torque_max_n_m


drop_stale_law_cache(globals())
