"""The in-hop low-level controller: the paper's three-part controller, run inside one env step.

One env step is one hop, apex to apex; the policy sets the leg stiffness and the touchdown angle at
the apex and the controller does the rest, every ``control_period_s`` and at the hop's events: the
leg placement and soft landing in flight (speed), the hip torque that holds the body level on
average over the hop (attitude), and the thrust that gives the next apex its height. Why each law
has the form it has (the stance attitude law, the energy-based thrust, the landing servo) is told in
``docs/design.md``, section "The in-hop controller: three parts".

Each law is one compiled (numba) function of ``(params, state, views, ...)``: ``params`` a record of
:data:`CONTROLLER_PARAMS` (gains and the robot, fixed for an env), ``state`` a record of
:data:`CONTROLLER_STATE` (what the controller remembers within and across hops), ``views`` the
``MujocoViews`` (``slip_env.mujoco_native``) of the model and data. The compiled hop loop
(:mod:`slip_env.hop_kernel`) calls them at every period and event; Python calls the same functions
where it needs a law outside a hop (the reset pose, the physics check). Records are passed by
reference: a law's writes to ``state`` are the caller's.
"""

from __future__ import annotations

import enum
import math

import numpy as np
from numba import njit

from slip_env import mujoco_native
from slip_env.config import ControllerConfig, HopperConfig
from slip_env.model import HopperIndices
from slip_env.mujoco_native import MujocoViews, mj_energy_pos, mj_energy_vel, mj_subtree_vel
from slip_model.numba_cache import drop_stale_cache

#: A stance counts as loaded (its contact losses are liftoffs, not impact chatter) past this compression, m.
LOADED_COMPRESSION_M = 1e-3
#: A liftoff needs the leg back within this fraction of its maximum compression (unloaded).
LIFTOFF_COMPRESSION_FRACTION = 0.25
#: The foot must stay off the floor this long for a contact loss to count as a liftoff, s.
LIFTOFF_DEBOUNCE_S = 5e-4
#: ``apex_law: predicted``: the fraction of the energy the push missed at a liftoff that the next stances
#: add to their target (an integral on the miss: it takes the steady error out of the apex height).
LIFTOFF_SHORTFALL_GAIN = 0.5
#: ... and the bound of that sum and of the misses it takes in, in the robot's weight x leg length (46 J for
#: the 31.5 kg robot on a 0.6 m leg): a stance that could not reach its target says nothing of the bias.
LIFTOFF_SHORTFALL_MAX_WEIGHT_LEGS = 0.25
#: Step (s) and largest number of steps of the stance prediction (:func:`predicted_vertical_energy_j`).
PREDICTION_STEP_S = 2.5e-4
PREDICTION_STEPS_MAX = 400
#: The push is solved to this energy (J), in at most this many predictions beyond the two bounds.
PUSH_SOLVER_TOLERANCE_J = 0.1
PUSH_SOLVER_STEPS_MAX = 8


class Phase(enum.IntEnum):
    """Where the hopper is in a hop (the env's step starts and ends at the apex)."""

    DESCENT = 0
    COMPRESSION = 1
    REBOUND = 2
    ASCENT = 3


# The phases as plain ints: what compiled code compares (an IntEnum member is a Python object).
DESCENT, COMPRESSION, REBOUND, ASCENT = (int(p) for p in Phase)

#: Fixed per env: the controller's gains, the robot's masses and lengths, and the indices of its parts.
CONTROLLER_PARAMS = np.dtype(
    [
        # gains and limits (ControllerConfig)
        ("control_period_s", "f8"),
        ("swing_kp_n_m_per_rad", "f8"),
        ("swing_kd_n_m_s_per_rad", "f8"),
        ("swing_torque_max_n_m", "f8"),
        ("retraction_speed_ratio", "f8"),
        ("retraction_offset_max_rad", "f8"),
        ("retraction_time_s", "f8"),
        ("pitch_kp_n_m_per_rad", "f8"),
        ("pitch_kd_n_m_s_per_rad", "f8"),
        ("pitch_torque_max_n_m", "f8"),
        ("leg_servo_kp_n_per_m", "f8"),
        ("leg_servo_kv_n_s_per_m", "f8"),
        ("leg_retraction_m", "f8"),
        ("leg_extension_lead_s", "f8"),
        ("landing_window_max_s", "f8"),
        ("landing_late_speed_ratio", "f8"),
        ("landing_release_height_m", "f8"),
        ("landing_speed_ratio", "f8"),
        ("retraction_late_speed_ratio", "f8"),
        ("traction_margin_rad", "f8"),
        ("ground_estimate_deadband_m", "f8"),
        ("thrust_height_gain", "f8"),
        ("thrust_max_n", "f8"),
        ("apex_law_predicted", "?"),
        ("thrust_pull_max_fraction", "f8"),
        # the robot (HopperConfig)
        ("total_mass_kg", "f8"),
        ("total_weight_n", "f8"),
        ("gravity_m_per_s2", "f8"),
        ("friction_angle_rad", "f8"),
        ("leg_rest_length_m", "f8"),
        ("foot_radius_m", "f8"),
        ("pivot_length_m", "f8"),
        ("leg_damping_n_s_per_m", "f8"),
        ("leg_extension_max_m", "f8"),
        ("segment_mass_kg", "f8"),
        ("segment_mass_ratio", "f8"),
        ("shank_com_m", "f8"),
        ("thigh_com_m", "f8"),
        ("leg_inertia_fixed_kg_m2", "f8"),
        ("inverse_body_inertia_per_kg_m2", "f8"),
        # 2.0, read at run time: see squared()
        ("square_exponent", "f8"),
        # where its parts are in MuJoCo's arrays (HopperIndices)
        ("qpos_x", "i8"),
        ("qpos_z", "i8"),
        ("qpos_pitch", "i8"),
        ("qpos_hip", "i8"),
        ("qpos_leg", "i8"),
        ("dof_x", "i8"),
        ("dof_z", "i8"),
        ("dof_pitch", "i8"),
        ("dof_hip", "i8"),
        ("dof_leg", "i8"),
        ("leg_joint", "i8"),
        ("hip_actuator", "i8"),
        ("leg_actuator", "i8"),
        ("torso_body", "i8"),
    ]
)

#: What the controller remembers: the spring and swing target of this hop, the thrust and brake
#: bookkeeping, the landing plan (``landing_window_s`` NaN = not started; ``late_since_s`` the clock
#: when the predicted touchdown passed with the foot still in the air, NaN = not passed), the rebound
#: loss measured in the previous stance, and the floor height it plans on (``ground_estimate_m``, from
#: its own footfalls).
CONTROLLER_STATE = np.dtype(
    [
        ("stiffness_n_per_m", "f8"),
        ("swing_target_rad", "f8"),
        ("rebound_loss_j", "f8"),
        ("thrust_force_n", "f8"),
        ("thrust_on", "?"),
        ("energy_max_compression_j", "f8"),
        ("compression_at_max_m", "f8"),
        ("energy_apex_j", "f8"),
        ("apex_speed_m_per_s", "f8"),
        ("energy_target_base_j", "f8"),
        ("thrust_work_j", "f8"),
        ("last_thrust_compression_m", "f8"),
        ("brake_work_j", "f8"),
        ("last_brake_compression_m", "f8"),
        ("leg_retracted", "?"),
        ("spring_slack", "?"),
        ("landing_window_s", "f8"),
        ("landing_released", "?"),
        ("touchdown_ahead", "?"),
        ("late_since_s", "f8"),
        ("ground_estimate_m", "f8"),
        ("liftoff_shortfall_j", "f8"),
        ("last_footfall_m", "f8"),
        ("landing_height_error_m", "f8"),
    ]
)


def controller_params(config: ControllerConfig, hopper: HopperConfig, ids: HopperIndices) -> np.ndarray:
    """A one-row :data:`CONTROLLER_PARAMS` array for this controller config, robot and model."""
    params = np.zeros(1, CONTROLLER_PARAMS)
    p = params[0]
    for name in (
        "control_period_s",
        "swing_kp_n_m_per_rad",
        "swing_kd_n_m_s_per_rad",
        "swing_torque_max_n_m",
        "retraction_speed_ratio",
        "retraction_offset_max_rad",
        "retraction_time_s",
        "pitch_kp_n_m_per_rad",
        "pitch_kd_n_m_s_per_rad",
        "pitch_torque_max_n_m",
        "leg_servo_kp_n_per_m",
        "leg_retraction_m",
        "leg_extension_lead_s",
        "landing_late_speed_ratio",
        "landing_release_height_m",
        "landing_speed_ratio",
        "retraction_late_speed_ratio",
        "traction_margin_rad",
        "ground_estimate_deadband_m",
        "thrust_height_gain",
        "thrust_max_n",
        "thrust_pull_max_fraction",
    ):
        p[name] = getattr(config, name)
    p["apex_law_predicted"] = config.apex_law == "predicted"
    p["landing_window_max_s"] = config.landing_window_s
    p["leg_servo_kv_n_s_per_m"] = 2.0 * config.leg_servo_damping_ratio * math.sqrt(
        config.leg_servo_kp_n_per_m * hopper.segment_mass_kg
    )
    total_mass = hopper.mass_kg + hopper.leg_mass_kg
    p["total_mass_kg"] = total_mass
    p["total_weight_n"] = total_mass * hopper.gravity_m_per_s2
    p["gravity_m_per_s2"] = hopper.gravity_m_per_s2
    p["friction_angle_rad"] = math.atan(hopper.friction_coefficient)
    p["leg_rest_length_m"] = hopper.leg_rest_length_m
    p["foot_radius_m"] = hopper.foot_radius_m
    p["pivot_length_m"] = hopper.leg_rest_length_m - hopper.foot_radius_m
    p["leg_damping_n_s_per_m"] = hopper.leg_damping_n_s_per_m
    p["leg_extension_max_m"] = hopper.leg_extension_max_m
    p["segment_mass_kg"] = hopper.segment_mass_kg
    p["segment_mass_ratio"] = hopper.segment_mass_kg / total_mass
    shank_length = hopper.leg_rest_length_m - hopper.thigh_length_m
    p["shank_com_m"] = hopper.thigh_length_m + 0.5 * shank_length
    p["thigh_com_m"] = 0.5 * hopper.thigh_length_m
    # thigh about the hip (a rod from the hip) + the shank about its own centre
    thigh_length = hopper.thigh_length_m
    p["leg_inertia_fixed_kg_m2"] = hopper.segment_mass_kg * (thigh_length**2 / 3.0 + shank_length**2 / 12.0)
    p["inverse_body_inertia_per_kg_m2"] = 1.0 / hopper.body_pitch_inertia_kg_m2
    p["square_exponent"] = 2.0
    for name in (
        "qpos_x",
        "qpos_z",
        "qpos_pitch",
        "qpos_hip",
        "qpos_leg",
        "dof_x",
        "dof_z",
        "dof_pitch",
        "dof_hip",
        "dof_leg",
        "leg_joint",
        "hip_actuator",
        "leg_actuator",
        "torso_body",
    ):
        p[name] = getattr(ids, name)
    return params


def new_controller_state() -> np.ndarray:
    """A one-row :data:`CONTROLLER_STATE` array (zeros; :func:`reset` sets it)."""
    return np.zeros(1, CONTROLLER_STATE)


# --- small helpers with Python's semantics ------------------------------------------------------
# Python's max(a, b) keeps a unless b is strictly larger, min(a, b) unless b is strictly smaller: the
# same ties (signed zeros) as the laws had when they were written in Python.
@njit(cache=True)
def py_max(a: float, b: float) -> float:
    return b if b > a else a


@njit(cache=True)
def py_min(a: float, b: float) -> float:
    return b if b < a else a


@njit(cache=True)
def squared(p, x: float) -> float:
    """``x ** 2`` as Python computes it: libm's ``pow(x, 2)``, which differs from ``x * x`` in the last bit
    about once in a thousand; with the exponent a run-time value, LLVM cannot turn it into ``x * x``.

    Why: the laws were Python first, and the hops they gave are the benchmark's reference; a last-bit
    difference in a landing grows over some 40 hops into a different run (docs/design.md).
    """
    return x**p.square_exponent


# --- the body -----------------------------------------------------------------------------------
@njit(cache=True)
def mechanical_energy(v: MujocoViews) -> float:
    """Total mechanical energy of the model, J: gravity + joint springs + kinetic."""
    mj_energy_pos(v.model_address, v.data_address)
    mj_energy_vel(v.model_address, v.data_address)
    return v.energy[0] + v.energy[1]


@njit(cache=True)
def ballistic_energy_j(p, v: MujocoViews) -> float:
    """The energy (J) that can raise the centre of mass: gravity + joint springs + ``1/2 M |v_com|^2``.

    Why not the whole kinetic energy: in stance the leg rotates back at ``u cos(theta) / l`` and the torso
    moves faster than the centre of mass; the motion of the parts about the centre of mass (tens of J at
    10-15 m/s) carries no height (docs/design.md, "The apex").
    """
    mj_energy_pos(v.model_address, v.data_address)
    mj_subtree_vel(v.model_address, v.data_address)
    vx, vz = v.subtree_linvel[0, 0], v.subtree_linvel[0, 2]
    return v.energy[0] + 0.5 * p.total_mass_kg * (vx * vx + vz * vz)


@njit(cache=True)
def apex_law_energy_j(p, v: MujocoViews) -> float:
    """The energy (J) the apex law books: :func:`ballistic_energy_j` (``apex_law: predicted``) or
    :func:`mechanical_energy` (``energy``)."""
    return ballistic_energy_j(p, v) if p.apex_law_predicted else mechanical_energy(v)


@njit(cache=True)
def hip_extension_rate(p, v: MujocoViews) -> float:
    """Rate (m/s) at which the hip moves away from a planted foot along the leg axis.

    ``vx sin(phi) + vz cos(phi)`` with ``phi`` the absolute leg angle. Maximum compression is where
    this turns positive: unlike the prismatic joint's own rate, it follows the 30 kg body, not the
    light shank that rattles on the ground for a few milliseconds after impact.
    """
    phi = v.qpos[p.qpos_pitch] + v.qpos[p.qpos_hip]
    return v.qvel[p.dof_x] * math.sin(phi) + v.qvel[p.dof_z] * math.cos(phi)


@njit(cache=True)
def leg_spring_energy_j(p, c, v: MujocoViews) -> float:
    """Energy (J) in the leg's joint spring now: 1/2 k (q - q_spring)^2."""
    q = v.qpos[p.qpos_leg] - v.qpos_spring[p.qpos_leg]
    return 0.5 * c.stiffness_n_per_m * q * q


@njit(cache=True)
def leg_force_n(p, c, v: MujocoViews) -> float:
    """Spring plus thrust force along the leg now, N (positive = pushing the foot down)."""
    spring = c.stiffness_n_per_m * v.qpos[p.qpos_leg]
    return spring + (c.thrust_force_n if c.thrust_on else 0.0)


@njit(cache=True)
def leg_inertia_kg_m2(p, compression_m: float) -> float:
    """Pitch inertia of thigh + shank about the hip at this compression, kg m^2."""
    shank_com = p.shank_com_m - compression_m
    return p.leg_inertia_fixed_kg_m2 + p.segment_mass_kg * shank_com * shank_com


# --- leg actuator modes -------------------------------------------------------------------------
@njit(cache=True)
def set_leg_servo(p, c, v: MujocoViews, target_compression_m: float, target_rate_m_per_s: float, feedforward_n: float):
    """Flight mode: servo on the compression and its rate, holding the spring (``+ k q``).

    ``F = Kp (q* - q) + Kv (q*' - q') + feedforward + k q``, positive = shortening the leg.
    """
    a = p.leg_actuator
    kp = p.leg_servo_kp_n_per_m
    v.actuator_gainprm[a, 0] = 1.0
    v.actuator_biasprm[a, 0] = 0.0
    v.actuator_biasprm[a, 1] = -kp + c.stiffness_n_per_m
    v.actuator_biasprm[a, 2] = -p.leg_servo_kv_n_s_per_m
    v.ctrl[a] = kp * target_compression_m + p.leg_servo_kv_n_s_per_m * target_rate_m_per_s + feedforward_n


@njit(cache=True)
def set_leg_force(p, c, v: MujocoViews, extension_force_n: float) -> None:
    """Stance mode: a plain force along the leg, positive = extending (pushing the foot down).

    While ``spring_slack`` is set (a touchdown with the leg still beyond rest length) the actuator
    also cancels the spring (``+ k q``), which would otherwise pull the foot up.
    """
    a = p.leg_actuator
    v.actuator_gainprm[a, 0] = 1.0
    v.actuator_biasprm[a, 0] = 0.0
    v.actuator_biasprm[a, 1] = c.stiffness_n_per_m if c.spring_slack else 0.0
    v.actuator_biasprm[a, 2] = 0.0
    v.ctrl[a] = -extension_force_n
    compression = v.qpos[p.qpos_leg]
    if extension_force_n < 0.0 and not c.spring_slack and compression > 0.0:
        # A hold-back is a fraction of the leg's passive force (spring and damping), step by step: as a force
        # held for a control period it outlasts that force's fall near liftoff and lifts the foot.
        fraction = -extension_force_n / (c.stiffness_n_per_m * compression)
        v.actuator_biasprm[a, 1] = fraction * c.stiffness_n_per_m
        v.actuator_biasprm[a, 2] = fraction * p.leg_damping_n_s_per_m
        v.ctrl[a] = 0.0


@njit(cache=True)
def take_up_slack(p, c, v: MujocoViews) -> None:
    """The leg has reached rest length in stance: from here on the spring acts in full."""
    c.spring_slack = False
    v.actuator_biasprm[p.leg_actuator, 1] = 0.0


@njit(cache=True)
def reset(p, c, v: MujocoViews) -> None:
    """Forget the previous hops (the rebound-loss estimate) and set the flight servos."""
    c.stiffness_n_per_m = v.jnt_stiffness[p.leg_joint]
    c.swing_target_rad = 0.0
    c.rebound_loss_j = 0.0
    c.thrust_force_n = 0.0
    c.thrust_on = False
    c.energy_max_compression_j = 0.0
    c.compression_at_max_m = 0.0
    c.energy_apex_j = 0.0
    c.apex_speed_m_per_s = 0.0
    c.energy_target_base_j = 0.0
    c.thrust_work_j = 0.0
    c.last_thrust_compression_m = 0.0
    c.brake_work_j = 0.0
    c.last_brake_compression_m = 0.0
    c.leg_retracted = False
    c.spring_slack = False
    c.landing_window_s = math.nan
    c.landing_released = False
    c.touchdown_ahead = False
    c.late_since_s = math.nan
    # The episode starts above the nominal floor, and the robot knows it.
    c.ground_estimate_m = 0.0
    c.liftoff_shortfall_j = 0.0
    c.last_footfall_m = 0.0
    c.landing_height_error_m = 0.0
    set_leg_servo(p, c, v, 0.0, 0.0, 0.0)
    v.ctrl[p.hip_actuator] = 0.0


# --- the ground it has stood on ------------------------------------------------------------------
@njit(cache=True)
def foot_height_m(p, v: MujocoViews) -> float:
    """Height (m) of the foot's lowest point, from the leg's kinematics: hip height, leg angle, compression."""
    qpos = v.qpos
    centre_distance = p.pivot_length_m - qpos[p.qpos_leg]
    return qpos[p.qpos_z] - centre_distance * math.cos(qpos[p.qpos_pitch] + qpos[p.qpos_hip]) - p.foot_radius_m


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


# --- flight: leg placement and soft landing ------------------------------------------------------
@njit(cache=True)
def time_to_touchdown_s(p, c, v: MujocoViews, touchdown_leg_angle_rad: float) -> float:
    """Ballistic time (s) until a rest-length leg at this angle reaches the estimated floor
    (``c.ground_estimate_m``, :func:`on_footfall`); 0 once that instant has passed.

    Predicted on the hopper's centre of mass, which internal forces (the swing, the landing
    servo pushing the body down as it pulls the shank up) cannot deflect, unlike the hip: the
    touchdown is when it falls to where it sits with the leg at rest length at this angle.
    """
    qpos, qvel = v.qpos, v.qvel
    angle = qpos[p.qpos_pitch] + qpos[p.qpos_hip]
    rate = qvel[p.dof_pitch] + qvel[p.dof_hip]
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
    the foot (0, the default: the leg stops where the predicted instant left it; above 0 it retracts on
    and a later touchdown lands steeper). Why 0: docs/design.md, "Ground it cannot see".
    """
    if late_s > 0.0:
        rate = p.retraction_late_speed_ratio * landing_rates(p, v, touchdown_leg_angle_rad, 0.0)[0]
        # A rate servo with a time constant of two control periods (the torque is held for one).
        return leg_inertia_kg_m2(p, v.qpos[p.qpos_leg]) * (rate - leg_rate_rad_per_s) / (2.0 * p.control_period_s)
    rate = landing_rates(p, v, touchdown_leg_angle_rad, py_min(time_to_touchdown, 1.0))[0]
    offset = retraction_offset_rad(p, rate)
    run_up_s = 2.0 * offset / rate if rate > 0.0 else 0.0
    last_plan_s = 0.25 * p.control_period_s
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
    start, zero with rate ``c`` at touchdown, at most ``4/27 c tau0``, which ``tau0`` keeps
    within 80 % of the joint's extension range. The feedforward holds the shank's acceleration
    and the centrifugal pull of the swinging leg (``m omega^2 r``).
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
        window = py_min(p.landing_window_max_s, 27.0 * 0.8 * p.leg_extension_max_m / (4.0 * shortening))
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


# --- the hip, every control period ---------------------------------------------------------------
@njit(cache=True)
def friction_torque_limit_n_m(p, c, v: MujocoViews, leg_angle_rad: float) -> float:
    """Largest stance hip torque that keeps the ground force inside the friction cone, N m.

    A hip torque ``tau`` adds a force ``tau / l`` across the leg to the force ``F`` along it; the
    ground force then leans ``atan(tau / (F l))`` off the leg axis, which itself leans
    ``|theta|`` off the vertical. Keeping the sum under ``atan(mu)`` with a 20 % margin:
    ``tau <= 0.8 tan(atan(mu) - |theta|) F l``.
    """
    compression = v.qpos[p.qpos_leg]
    leg_force = leg_force_n(p, c, v)
    spare_angle = p.friction_angle_rad - abs(leg_angle_rad)
    if leg_force <= 0.0 or spare_angle <= 0.0:
        return 0.0
    return 0.8 * math.tan(spare_angle) * leg_force * (p.leg_rest_length_m - compression)


@njit(cache=True)
def traction_torque_n_m(p, c, v: MujocoViews, leg_angle_rad: float) -> float:
    """Stance hip torque (N m) that turns the ground force back inside the friction cone.

    For a compressing leg leaning ``|theta|`` at or beyond the friction angle (an early touchdown on a bump
    lands flatter than planned) the spring's own force would drag the foot along the floor. A hip torque
    ``tau`` adds ``tau / l`` across the leg, and the ground force leans ``theta + atan(tau / (F l))``
    off the vertical; this is the torque that leans it ``traction_margin_rad`` inside the cone (the sign
    opposite to ``theta``). :func:`update` calls it only in the compression of a leg whose foot is ahead
    of the hip, never for a leg inside the cone, so the hops of a landing at the commanded angle are those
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
def update(p, c, v: MujocoViews, phase: int, time_s: float) -> None:
    """Write the hip torque for ``phase`` (and the stance thrust or brake), release the leg
    retraction when due: the law of every control period. ``time_s``: the clock (MuJoCo's), s."""
    qpos, qvel = v.qpos, v.qvel
    pitch = qpos[p.qpos_pitch]
    pitch_rate = qvel[p.dof_pitch]
    if phase == REBOUND and c.thrust_on:
        update_thrust(p, c, v)
    elif phase == COMPRESSION and c.brake_work_j > 0.0:
        update_brake(p, c, v)
    if phase in (COMPRESSION, REBOUND):
        # pitch - pitch_0 and H / I_body: the stance attitude law (docs/design.md).
        leg_angle = pitch + qpos[p.qpos_hip]
        leg_inertia = leg_inertia_kg_m2(p, qpos[p.qpos_leg])
        mj_subtree_vel(v.model_address, v.data_address)
        momentum = v.subtree_angmom[p.torso_body, 1]
        torque = p.pitch_kp_n_m_per_rad * (pitch + leg_inertia * p.inverse_body_inertia_per_kg_m2 * leg_angle) + (
            p.pitch_kd_n_m_s_per_rad * p.inverse_body_inertia_per_kg_m2 * momentum
        )
        limit = py_min(p.pitch_torque_max_n_m, friction_torque_limit_n_m(p, c, v, leg_angle))
        if phase == COMPRESSION and -leg_angle >= p.friction_angle_rad:
            torque = traction_torque_n_m(p, c, v, leg_angle)
            limit = p.pitch_torque_max_n_m
    else:
        leg_angle = pitch + qpos[p.qpos_hip]
        leg_rate = pitch_rate + qvel[p.dof_hip]
        target = c.swing_target_rad
        late_s = 0.0
        if phase == DESCENT:
            time_to_touchdown = time_to_touchdown_s(p, c, v, target)
            # Late only once a touchdown predicted ahead has not come: a descent that starts below the
            # planned touchdown height (a low apex) is not a lower floor, and its leg still swings to the command.
            if time_to_touchdown > 0.0:
                c.touchdown_ahead = True
                c.late_since_s = math.nan
            elif c.touchdown_ahead:
                if math.isnan(c.late_since_s):
                    c.late_since_s = time_s
                late_s = time_s - c.late_since_s
            if c.leg_retracted and time_to_touchdown < p.leg_extension_lead_s:
                c.leg_retracted = False
            if not c.leg_retracted:
                update_landing(p, c, v, target, time_to_touchdown, leg_rate)
        else:
            time_to_touchdown = math.inf
        torque = swing_torque_n_m(p, v, target, leg_angle, leg_rate, time_to_touchdown, late_s)
        limit = p.swing_torque_max_n_m
    v.ctrl[p.hip_actuator] = py_min(py_max(torque, -limit), limit)


# --- the hop's events ----------------------------------------------------------------------------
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
    # Stay retracted: the servo extends the leg leg_extension_lead_s before touchdown (see update).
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
    removes ``thrust_height_gain * M g * excess`` (:func:`update_brake`).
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
def update_brake(p, c, v: MujocoViews) -> None:
    """Compression, every control period: push against the compression to take out ``brake_work_j``.

    The remaining work is spread over the compression still expected (that of the previous
    stance, at least 1 cm), so the push is done by maximum compression.
    """
    compression = v.qpos[p.qpos_leg]
    c.brake_work_j -= c.thrust_force_n * py_max(compression - c.last_brake_compression_m, 0.0)
    c.last_brake_compression_m = compression
    expected = py_max(c.compression_at_max_m - compression, 0.01)
    c.thrust_force_n = py_min(py_max(c.brake_work_j, 0.0) / expected, p.thrust_max_n)
    set_leg_force(p, c, v, c.thrust_force_n)


@njit(cache=True)
def target_apex_energy_j(p, c, forward_speed_m_per_s: float) -> float:
    """The energy (J) the stance should end with at this forward speed: the target apex's vertical energy
    (:func:`on_max_compression`) plus ``1/2 M vx^2``, the forward part following the speed the push has."""
    return c.energy_target_base_j + 0.5 * p.total_mass_kg * squared(p, forward_speed_m_per_s)


@njit(cache=True)
def thrust_for_now(p, c, v: MujocoViews, energy_now_j: float) -> float:
    """The constant push (N) that would finish the stance with the target apex energy (docs/design.md)."""
    compression = v.qpos[p.qpos_leg]
    target_j = target_apex_energy_j(p, c, v.qvel[p.dof_x])
    remaining_loss_j = c.rebound_loss_j * py_max(compression, 0.0) / c.compression_at_max_m
    work_j = target_j - energy_now_j + remaining_loss_j
    # The actuator pushes, never pulls: a pull would lift the foot and unload the stance leg.
    return py_min(py_max(work_j / py_max(compression, 0.01), 0.0), p.thrust_max_n)


@njit(cache=True)
def _slip_acceleration(p, stiffness_n_per_m: float, push_n: float, x_m: float, z_m: float) -> tuple[float, float]:
    """Acceleration (m/s^2) of the point mass ``M`` at ``(x, z)`` from the foot, on a massless spring leg."""
    r = math.sqrt(x_m * x_m + z_m * z_m)
    force = py_max(stiffness_n_per_m * (p.pivot_length_m - r) + push_n, 0.0)
    scale = force / (p.total_mass_kg * r)
    return scale * x_m, scale * z_m - p.gravity_m_per_s2


@njit(cache=True)
def predicted_vertical_energy_j(p, c, v: MujocoViews, push_n: float) -> float:
    """The vertical energy ``M g z + 1/2 M vz^2`` (J) of the centre of mass at the coming liftoff, if the leg
    added ``push_n`` along itself from now on (valid after :func:`ballistic_energy_j`).

    The rest of the stance as a spring-mass runner: RK4 from the hip's place over the foot with the centre
    of mass's velocity, until the leg is back at rest length and lengthening. Why predicted, not balanced:
    the spring's energy returns partly as forward speed, partly as height, in a split the leg angles still to
    come set; after a steep landing the last centimetres speed the runner up and take it from the height.
    """
    qpos = v.qpos
    angle = qpos[p.qpos_pitch] + qpos[p.qpos_hip]
    distance = p.pivot_length_m - qpos[p.qpos_leg]
    x, z = distance * math.sin(angle), distance * math.cos(angle)
    vx, vz = v.subtree_linvel[0, 0], v.subtree_linvel[0, 2]
    z_start = z
    k, h = c.stiffness_n_per_m, PREDICTION_STEP_S
    rest = p.pivot_length_m
    previous_r, previous_z, previous_vz = math.sqrt(x * x + z * z), z, vz
    for _ in range(PREDICTION_STEPS_MAX):
        r = math.sqrt(x * x + z * z)
        if r >= rest and vx * x + vz * z > 0.0:
            # Back to the rest-length crossing within the last step (linear): the liftoff of the model.
            if r > previous_r:
                fraction = (rest - previous_r) / (r - previous_r)
                z = previous_z + fraction * (z - previous_z)
                vz = previous_vz + fraction * (vz - previous_vz)
            break
        previous_r, previous_z, previous_vz = r, z, vz
        ax1, az1 = _slip_acceleration(p, k, push_n, x, z)
        ax2, az2 = _slip_acceleration(p, k, push_n, x + 0.5 * h * vx, z + 0.5 * h * vz)
        ax3, az3 = _slip_acceleration(
            p, k, push_n, x + 0.5 * h * (vx + 0.5 * h * ax1), z + 0.5 * h * (vz + 0.5 * h * az1)
        )
        ax4, az4 = _slip_acceleration(p, k, push_n, x + h * (vx + 0.5 * h * ax2), z + h * (vz + 0.5 * h * az2))
        x += h * (vx + h * (ax1 + ax2 + ax3) / 6.0)
        z += h * (vz + h * (az1 + az2 + az3) / 6.0)
        vx += h * (ax1 + 2.0 * ax2 + 2.0 * ax3 + ax4) / 6.0
        vz += h * (az1 + 2.0 * az2 + 2.0 * az3 + az4) / 6.0
    com_z = v.subtree_com[0, 2] + (z - z_start)
    return p.total_weight_n * com_z + 0.5 * p.total_mass_kg * vz * vz


@njit(cache=True)
def predicted_push_n(p, c, v: MujocoViews) -> float:
    """``apex_law: predicted``: the constant push (N, negative = holding the spring back) whose predicted
    liftoff (:func:`predicted_vertical_energy_j`) reaches the target apex, less the losses still to come.

    The hold-back takes an excess out too (a landing flatter than planned turns forward speed into height),
    at most ``thrust_pull_max_fraction`` of the spring, so the leg keeps pressing the foot on the floor.
    """
    compression = v.qpos[p.qpos_leg]
    remaining_loss_j = c.rebound_loss_j * py_max(compression, 0.0) / c.compression_at_max_m
    target_j = c.energy_target_base_j + remaining_loss_j + c.liftoff_shortfall_j
    low = -p.thrust_pull_max_fraction * c.stiffness_n_per_m * py_max(compression, 0.0)
    high = p.thrust_max_n
    energy_low = predicted_vertical_energy_j(p, c, v, low)
    if energy_low >= target_j:
        return low
    energy_high = predicted_vertical_energy_j(p, c, v, high)
    if energy_high <= target_j:
        return high
    # The liftoff energy grows with the push, nearly in proportion: bracketing secant steps (Illinois).
    push, side = low, 0
    for _ in range(PUSH_SOLVER_STEPS_MAX):
        push = low + (target_j - energy_low) * (high - low) / (energy_high - energy_low)
        miss_j = predicted_vertical_energy_j(p, c, v, push) - target_j
        if abs(miss_j) <= PUSH_SOLVER_TOLERANCE_J:
            break
        if miss_j < 0.0:
            low, energy_low = push, miss_j + target_j
            if side == -1:
                energy_high = target_j + 0.5 * (energy_high - target_j)
            side = -1
        else:
            high, energy_high = push, miss_j + target_j
            if side == 1:
                energy_low = target_j + 0.5 * (energy_low - target_j)
            side = 1
    return push


@njit(cache=True)
def push_for_now(p, c, v: MujocoViews, energy_now_j: float) -> float:
    """The rebound's push now (N): :func:`predicted_push_n` or :func:`thrust_for_now`, as ``apex_law`` says."""
    return predicted_push_n(p, c, v) if p.apex_law_predicted else thrust_for_now(p, c, v, energy_now_j)


@njit(cache=True)
def liftoff_energy_j(p, c, v: MujocoViews) -> float:
    """The energy (J) of the liftoff the apex law books: the spring's energy left in the leg goes into the
    shank, not the centre of mass, so the predicted law counts it as a loss."""
    if p.apex_law_predicted:
        return ballistic_energy_j(p, v) - leg_spring_energy_j(p, c, v)
    return mechanical_energy(v)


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
def push_work_j(push_n: float, from_m: float, to_m: float) -> float:
    """The work (J) of a push set to ``push_n`` at compression ``from_m`` as the leg extends to ``to_m``: a
    push is held constant, a hold-back (< 0) follows the spring (:func:`set_leg_force`), ``push / q0 * q``."""
    if push_n < 0.0 and from_m > 0.0:
        return push_n * (from_m * from_m - py_max(to_m, 0.0) ** 2) / (2.0 * from_m)
    return push_n * (from_m - to_m)


@njit(cache=True)
def update_thrust(p, c, v: MujocoViews) -> None:
    """Rebound, every control period: book the work done so far and re-aim the push."""
    compression = v.qpos[p.qpos_leg]
    c.thrust_work_j += push_work_j(c.thrust_force_n, c.last_thrust_compression_m, compression)
    c.last_thrust_compression_m = compression
    c.thrust_force_n = push_for_now(p, c, v, apex_law_energy_j(p, v))
    set_leg_force(p, c, v, c.thrust_force_n)


@njit(cache=True)
def set_thrust(p, c, v: MujocoViews, on: bool) -> None:
    """Switch the rebound thrust on or off (off while the foot is in the air)."""
    c.thrust_on = on
    set_leg_force(p, c, v, c.thrust_force_n if on else 0.0)


@njit(cache=True)
def on_liftoff(p, c, v: MujocoViews, liftoff_compression_m: float, liftoff_energy_j: float) -> None:
    """Measure the rebound loss for the next hop, then retract the leg for the swing."""
    thrust_work_j = c.thrust_work_j + push_work_j(c.thrust_force_n, c.last_thrust_compression_m, liftoff_compression_m)
    c.rebound_loss_j = py_max(c.energy_max_compression_j + thrust_work_j - liftoff_energy_j, 0.0)
    if p.apex_law_predicted:
        # What the push still missed (the loss it books comes late, where too little compression is left).
        target_j = target_apex_energy_j(p, c, v.subtree_linvel[0, 0])
        miss_j = target_j - liftoff_energy_j
        bound_j = LIFTOFF_SHORTFALL_MAX_WEIGHT_LEGS * p.total_weight_n * p.leg_rest_length_m
        if abs(miss_j) <= bound_j:
            shortfall_j = c.liftoff_shortfall_j + LIFTOFF_SHORTFALL_GAIN * miss_j
            c.liftoff_shortfall_j = py_min(py_max(shortfall_j, -bound_j), bound_j)
    c.thrust_on = False
    c.spring_slack = False
    set_leg_servo(p, c, v, p.leg_retraction_m, 0.0, 0.0)
    c.leg_retracted = True


# --- liftoff -------------------------------------------------------------------------------------
#: The liftoff detector's memory: whether the leg has rebounded, the run of steps without contact
#: and the time of its first step (NaN until a liftoff candidate); its state is kept beside it.
LIFTOFF_STATE = np.dtype(
    [
        ("debounce_steps", "i8"),
        ("rebounding", "?"),
        ("steps_without_contact", "i8"),
        ("liftoff_time_s", "f8"),
    ]
)


def liftoff_debounce_steps(timestep_s: float) -> int:
    """Physics steps a contact absence must last to count as a liftoff at this step size."""
    return max(1, round(LIFTOFF_DEBOUNCE_S / timestep_s))


@njit(cache=True)
def liftoff_reset(detector) -> None:
    """Forget the last stance (a new hop starts)."""
    detector.rebounding = False
    detector.steps_without_contact = 0
    detector.liftoff_time_s = math.nan


@njit(cache=True)
def liftoff_update(
    detector,
    in_contact: bool,
    max_compression_m: float,
    extension_rate_m_per_s: float,
    compression_m: float,
    time_s: float,
    qpos: np.ndarray,
    qvel: np.ndarray,
    liftoff_qpos: np.ndarray,
    liftoff_qvel: np.ndarray,
) -> bool:
    """Feed one physics step; True once the liftoff is confirmed.

    A liftoff is a contact loss (i) after the leg has rebounded (compressed past
    :data:`LOADED_COMPRESSION_M` and the body moving away from the foot again, see
    :func:`hip_extension_rate`), (ii) with the leg back within :data:`LIFTOFF_COMPRESSION_FRACTION`
    of its maximum compression (a loaded leg cannot leave the ground, so a loss at maximum
    compression is never a liftoff), that (iii) lasts :data:`LIFTOFF_DEBOUNCE_S`; its time
    (``liftoff_time_s``) and state (copied into ``liftoff_qpos``, ``liftoff_qvel``) are those of the
    first step without contact.
    """
    detector.rebounding = detector.rebounding or (
        max_compression_m > LOADED_COMPRESSION_M and extension_rate_m_per_s > 0
    )
    near_rest = compression_m <= LIFTOFF_COMPRESSION_FRACTION * max_compression_m
    if in_contact or not detector.rebounding or not near_rest:
        detector.steps_without_contact = 0
        return False
    if detector.steps_without_contact == 0:
        detector.liftoff_time_s = time_s
        liftoff_qpos[:] = qpos
        liftoff_qvel[:] = qvel
    detector.steps_without_contact += 1
    return detector.steps_without_contact >= detector.debounce_steps


class LiftoffDetector:
    """Liftoff from MuJoCo's contacts, one physics step at a time (:func:`liftoff_update`'s rule),
    for loops written in Python (the physics check); the hop loop calls the same law compiled."""

    def __init__(self, timestep_s: float) -> None:
        self._state = np.zeros(1, LIFTOFF_STATE)
        self._record = self._state[0]
        self._record["debounce_steps"] = liftoff_debounce_steps(timestep_s)
        self._qpos = np.zeros(0)
        self._qvel = np.zeros(0)
        self.reset()

    @property
    def debounce_steps(self) -> int:
        return int(self._record["debounce_steps"])

    @property
    def rebounding(self) -> bool:
        return bool(self._record["rebounding"])

    @property
    def steps_without_contact(self) -> int:
        return int(self._record["steps_without_contact"])

    @property
    def liftoff_state(self) -> tuple[float, np.ndarray, np.ndarray] | None:
        """``(time s, qpos, qvel)`` of the first step of the last contact absence, None before one."""
        time_s = float(self._record["liftoff_time_s"])
        if math.isnan(time_s):
            return None
        return time_s, self._qpos.copy(), self._qvel.copy()

    def reset(self) -> None:
        liftoff_reset(self._record)

    def update(
        self, in_contact: bool, max_compression_m: float, extension_rate_m_per_s: float, data, compression_m: float
    ) -> bool:
        """Feed one physics step of ``data`` (an ``MjData``); True once the liftoff is confirmed."""
        if self._qpos.shape != data.qpos.shape:
            self._qpos, self._qvel = np.zeros_like(data.qpos), np.zeros_like(data.qvel)
        return bool(
            liftoff_update(
                self._record,
                bool(in_contact),
                float(max_compression_m),
                float(extension_rate_m_per_s),
                float(compression_m),
                float(data.time),
                data.qpos,
                data.qvel,
                self._qpos,
                self._qvel,
            )
        )


# The laws call MuJoCo through mujoco_native's declarations: their cache follows that file and MuJoCo's version.
drop_stale_cache(globals(), depends_on=[mujoco_native.__file__], key=mujoco_native.CACHE_KEY)
