"""The MuJoCo hopper as a SLIP: one stance from a given touchdown state, for comparison with the exact model.

:func:`mujoco_stance` builds the env's own model (same template, timestep, contact) with the leg
mass made negligible and leg/hip damping off, places the foot on the ground with the leg at rest
length and angle ``-touchdown_angle`` (behind the vertical: the foot ahead of the hip), gives the
body the velocity ``(forward_speed, vertical_speed)`` and the leg joints the rates that keep the
foot still, and steps MuJoCo until the foot-floor contact disappears. No hip torque and no thrust
act; with the hip at the body's centre of mass and a massless leg the pitch stays put by itself.

The result has the fields of :class:`slip_model.stance.StanceResult` that a stance measures, so a
test can compare it with :func:`slip_model.stance.simulate_stance` field by field.
"""

from __future__ import annotations

import dataclasses
import math

import mujoco
import numpy as np

from slip_env.config import ControllerConfig, EnvConfig, HopperConfig
from slip_env.controller import controller_params, hip_extension_rate, leg_angle_rad
from slip_env.liftoff import LIFTOFF_STATE, liftoff_debounce_steps, liftoff_reset, liftoff_update
from slip_env.model import HopperIndices, build_model
from slip_env.mujoco_native import views_of
from slip_model.stance import NoStanceSolutionError, numerical_stiffness, simulate_stance

#: Body : leg mass ratio that makes the leg's inertia negligible in the check.
NEGLIGIBLE_LEG_MASS_RATIO = 1000

#: The check's robot: its body mass (kg) ...
CHECK_MASS_KG = 30.0
#: ... and leg length (m); every case lands at ...
CHECK_LEG_M = 0.6
#: ... this vertical speed (m/s).
CHECK_VERTICAL_SPEED_M_PER_S = -1.0
#: The grid's forward speeds (m/s), past the paper's 8 m/s to 15 ...
CHECK_SPEEDS_M_PER_S = (1.0, 2.0, 3.0, 6.0, 10.0, 12.0, 15.0)
#: ... and touchdown angles (deg).
CHECK_ANGLES_DEG = (10.0, 15.0, 20.0, 25.0, 30.0, 35.0)
#: :func:`mujoco_stance`'s leg may compress this fraction of its rest length ...
COMPRESSION_RANGE_FRACTION = 0.45
#: ... which is the check's prismatic range (m).
CHECK_COMPRESSION_RANGE_M = COMPRESSION_RANGE_FRACTION * CHECK_LEG_M
#: A stance whose body drops below this fraction of the rest length is a fall.
FALL_HEIGHT_FRACTION = 0.1


class LiftoffDetector:
    """Liftoff from MuJoCo's contacts, one physics step at a time (:func:`slip_env.liftoff.liftoff_update`'s
    rule), for loops written in Python (this check); the hop loop calls the same rule compiled."""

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


@dataclasses.dataclass(frozen=True)
class MujocoStance:
    """One MuJoCo stance. SI units; angles in rad from the vertical, positive ahead of it.

    Attributes:
        outcome: ``"liftoff"``, or ``"fall"`` if the body dropped below 10 % of the rest length,
            or ``"timeout"`` if the foot stayed down for ``max_time_s``.
        stance_time: contact duration, s (to the first physics step with no foot-floor contact).
        liftoff_angle: absolute leg angle (body pitch + hip angle) at liftoff, rad.
        liftoff_velocity: body ``(vx, vz)`` at liftoff, m/s.
        max_compression: largest leg compression, m.
        peak_leg_force: largest spring force ``k * compression``, N.
        max_foot_slip: largest horizontal travel of the foot centre during the stance, m.
        max_pitch: largest ``|body pitch|`` during the stance, rad.
    """

    outcome: str
    stance_time: float
    liftoff_angle: float
    liftoff_velocity: tuple[float, float]
    max_compression: float
    peak_leg_force: float
    max_foot_slip: float
    max_pitch: float


def mujoco_stance(
    mass: float,
    leg_length: float,
    stiffness: float,
    touchdown_angle: float,
    forward_speed: float,
    vertical_speed: float,
    *,
    gravity: float = 9.81,
    hopper: HopperConfig | None = None,
    max_time_s: float = 2.0,
) -> MujocoStance:
    """Simulate one passive stance of the hopper in MuJoCo (arguments as in ``simulate_stance``).

    ``hopper`` supplies everything else (timestep, integrator, contact, foot radius); its mass, leg
    length, gravity, leg mass and dampings are replaced by the SLIP values.
    """
    config = dataclasses.replace(
        hopper or HopperConfig(),
        mass_kg=mass,
        leg_rest_length_m=leg_length,
        thigh_length_m=0.5 * leg_length,
        leg_compression_max_m=COMPRESSION_RANGE_FRACTION * leg_length,
        gravity_m_per_s2=gravity,
        body_to_leg_mass_ratio=NEGLIGIBLE_LEG_MASS_RATIO,
        leg_damping_n_s_per_m=0.0,
        hip_damping_n_m_s_per_deg=0.0,
    )
    model = build_model(config)
    ids = HopperIndices.of(model)
    model.jnt_stiffness[ids.leg_joint] = stiffness
    data = mujoco.MjData(model)
    _land(data, ids, config.foot_radius_m, leg_length, touchdown_angle, forward_speed, vertical_speed)
    mujoco.mj_forward(model, data)
    foot_x0 = float(data.geom_xpos[ids.foot_geom][0])

    max_compression = 0.0
    max_slip = 0.0
    max_pitch = 0.0
    liftoff = LiftoffDetector(model.opt.timestep)
    params, views = controller_params(ControllerConfig(), config, ids)[0], views_of(model, data)
    outcome = "timeout"
    while data.time < max_time_s:
        mujoco.mj_step(model, data)
        compression = float(data.qpos[ids.qpos_leg])
        max_compression = max(max_compression, compression)
        max_slip = max(max_slip, abs(float(data.geom_xpos[ids.foot_geom][0]) - foot_x0))
        max_pitch = max(max_pitch, abs(float(data.qpos[ids.qpos_pitch])))
        if liftoff.update(data.ncon > 0, max_compression, hip_extension_rate(params, views), data, compression):
            outcome = "liftoff"
            break
        if data.qpos[ids.qpos_z] < FALL_HEIGHT_FRACTION * leg_length:
            outcome = "fall"
            break
    state = liftoff.liftoff_state if outcome == "liftoff" else _state(data)
    stance_time, qpos, qvel = state
    return MujocoStance(
        outcome=outcome,
        stance_time=stance_time,
        liftoff_angle=float(leg_angle_rad(params, qpos)),
        liftoff_velocity=(float(qvel[ids.dof_x]), float(qvel[ids.dof_z])),
        max_compression=max_compression,
        peak_leg_force=stiffness * max_compression,
        max_foot_slip=max_slip,
        max_pitch=max_pitch,
    )


def _land(
    data: mujoco.MjData, ids: HopperIndices, radius: float, leg_length: float, touchdown_angle: float,
    forward_speed: float, vertical_speed: float,
) -> None:
    """The touchdown state: the foot sphere resting on the floor at x = 0, the leg pivoting about its centre at
    rest length and ``-touchdown_angle``, the body at ``(forward_speed, vertical_speed)`` and the leg's rates
    those that keep the foot still."""
    pivot_length = leg_length - radius
    hip_x = -pivot_length * math.sin(touchdown_angle)
    hip_z = radius + pivot_length * math.cos(touchdown_angle)
    data.qpos[ids.qpos_x] = hip_x
    data.qpos[ids.qpos_z] = hip_z
    data.qpos[ids.qpos_hip] = -touchdown_angle
    rel_x, rel_z = hip_x, hip_z - radius
    data.qvel[ids.dof_x] = forward_speed
    data.qvel[ids.dof_z] = vertical_speed
    # Leg rates that keep the foot still: l' = r.v / l, theta' = (z u - x v) / l^2.
    data.qvel[ids.dof_leg] = -(rel_x * forward_speed + rel_z * vertical_speed) / pivot_length
    data.qvel[ids.dof_hip] = (rel_z * forward_speed - rel_x * vertical_speed) / pivot_length**2


def check_stiffness(speed_m_per_s: float, angle_deg: float) -> float:
    """The exact solver's symmetric-stance stiffness (N/m) of one grid case (raises NoStanceSolutionError)."""
    return numerical_stiffness(
        CHECK_MASS_KG,
        CHECK_LEG_M,
        math.radians(angle_deg),
        speed_m_per_s,
        CHECK_VERTICAL_SPEED_M_PER_S,
        criterion="symmetric",
    ).stiffness


def physics_check_cases() -> list[tuple[float, float]]:
    """(speed m/s, angle deg) pairs of the grid whose exact symmetric stance the hopper can make.

    Left out: cases with no symmetric stance, those whose stiffness is outside the env's stiffness
    action range, and those whose exact stance compresses the leg beyond the check's prismatic range.
    """
    env = EnvConfig()
    cases = []
    for speed in CHECK_SPEEDS_M_PER_S:
        for angle_deg in CHECK_ANGLES_DEG:
            try:
                stiffness = check_stiffness(speed, angle_deg)
            except NoStanceSolutionError:
                continue
            if not env.stiffness_min_n_per_m <= stiffness <= env.stiffness_max_n_per_m:
                continue
            exact = simulate_stance(
                CHECK_MASS_KG, CHECK_LEG_M, stiffness, math.radians(angle_deg), speed, CHECK_VERTICAL_SPEED_M_PER_S
            )
            if exact.max_compression < CHECK_COMPRESSION_RANGE_M:
                cases.append((speed, angle_deg))
    return cases


def check_against_exact(
    speed_m_per_s: float, angle_deg: float, hopper: HopperConfig | None = None
) -> tuple[float, float]:
    """One grid case: (relative stance-time error, liftoff-angle error in deg) of MuJoCo vs the exact stance.

    A MuJoCo stance that does not lift off counts as an infinite error.
    """
    stiffness = check_stiffness(speed_m_per_s, angle_deg)
    args = (CHECK_MASS_KG, CHECK_LEG_M, stiffness, math.radians(angle_deg), speed_m_per_s, CHECK_VERTICAL_SPEED_M_PER_S)
    exact = simulate_stance(*args)
    sim = mujoco_stance(*args, hopper=hopper)
    if sim.outcome != "liftoff":
        return math.inf, math.inf
    return abs(sim.stance_time / exact.stance_time - 1.0), abs(math.degrees(sim.liftoff_angle - exact.liftoff_angle))


def _state(data: mujoco.MjData) -> tuple[float, np.ndarray, np.ndarray]:
    return float(data.time), data.qpos.copy(), data.qvel.copy()
