"""One hop of the MuJoCo hopper, apex to apex: the physics loop, its events and its measurements.

:class:`HopSimulator` owns the compiled model, its data and the :class:`ThreePartController`. Its
:meth:`HopSimulator.run_hop` steps MuJoCo until the next apex (or a termination) and returns a
:class:`HopMeasurement`.

Steps: far from any event the loop advances one control period at ``flight_timestep_s`` (``nstep``
physics steps in one ``mj_step`` call); near touchdown (the foot closer to the floor than it can
travel in a period), during the soft landing (a few steps per update), in stance (every step, so
that contact, dropouts and liftoff are seen at every step) and before the apex (the ballistic time
to it under 1.5 periods) it steps at ``timestep_s``. Events are therefore located to one stance
step; the slow checks (slip, termination) run once per control period.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable

import mujoco
import numpy as np

from slip_env.config import ControllerConfig, EnvConfig, HopperConfig
from slip_env.controller import (
    LOADED_COMPRESSION_M,
    LiftoffDetector,
    Phase,
    ThreePartController,
    hip_extension_rate,
    mechanical_energy,
)
from slip_env.model import HopperIndices, build_model

#: Update interval of the soft-landing servo in the last ``landing_window_s`` before touchdown, s.
LANDING_UPDATE_S = 1e-4

#: MuJoCo warnings that mean the simulation went unstable or overflowed.
UNSTABLE_WARNINGS = (
    mujoco.mjtWarning.mjWARN_BADQACC,
    mujoco.mjtWarning.mjWARN_BADQPOS,
    mujoco.mjtWarning.mjWARN_BADQVEL,
    mujoco.mjtWarning.mjWARN_CONTACTFULL,
    mujoco.mjtWarning.mjWARN_CNSTRFULL,
)
_UNSTABLE_WARNING_INDICES = np.array([int(w) for w in UNSTABLE_WARNINGS])


@dataclasses.dataclass
class HopMeasurement:
    """What one hop measured. SI units; angles from the vertical (rad); NaN = not reached.

    ``touchdown_angle`` is the magnitude behind the vertical, ``liftoff_angle`` the signed angle
    ahead of it (both of the leg axis: body pitch + hip angle). ``foot_slip`` is the largest sliding
    of the foot over the floor (the travel of the sphere's centre less its rolling); ``contact_dropouts``
    the number of stance physics steps without a foot-floor contact.
    """

    stance_time: float = math.nan
    touchdown_angle: float = math.nan
    liftoff_angle: float = math.nan
    touchdown_vertical_speed: float = math.nan
    max_compression: float = math.nan
    peak_leg_force: float = math.nan
    thrust_force: float = math.nan
    foot_slip: float = math.nan
    contact_dropouts: int = 0
    apex_height: float = math.nan
    forward_speed: float = math.nan
    termination: str | None = None


class HopSimulator:
    """The hopper's model, data and low-level controller, stepped one hop at a time."""

    def __init__(self, hopper: HopperConfig, controller: ControllerConfig, env: EnvConfig) -> None:
        self.hopper = hopper
        self.env_config = env
        self.model = build_model(hopper)
        self.data = mujoco.MjData(self.model)
        self.ids = HopperIndices.of(self.model)
        self.controller = ThreePartController(controller, hopper, self.model, self.data, self.ids)
        self.stance_timestep_s = hopper.timestep_s
        self.flight_timestep_s = hopper.flight_timestep_s
        self.steps_per_period = max(1, round(controller.control_period_s / hopper.flight_timestep_s))
        self.period_s = self.steps_per_period * hopper.flight_timestep_s
        self.liftoff = LiftoffDetector(self.model.opt.timestep)
        self.physics_steps = 0
        self._warning_counts = self.data.warning.number

    # --- state --------------------------------------------------------------------------------
    def reset_to_apex(
        self, height_m: float, forward_speed_m_per_s: float, leg_angle_rad: float, stiffness: float
    ) -> None:
        """Put the hopper at a flight apex: body at ``height_m`` moving at ``forward_speed_m_per_s``,
        level and still, leg at rest length aimed for a touchdown at absolute angle ``leg_angle_rad``.

        The leg waits ahead of that angle by the swing's retraction offset, where a hop's ascent
        leaves it (:meth:`ThreePartController.retraction_offset_rad`): a first descent that had to
        swing it there as well would land late at high speed.
        """
        m, d, ids, ctrl = self.model, self.data, self.ids, self.controller
        mujoco.mj_resetData(m, d)
        m.jnt_stiffness[ids.leg_joint] = stiffness
        d.qpos[ids.qpos_z] = height_m
        d.qpos[ids.qpos_hip] = leg_angle_rad
        d.qvel[ids.dof_x] = forward_speed_m_per_s
        ctrl.reset()
        ctrl.swing_target_rad = leg_angle_rad
        mujoco.mj_forward(m, d)
        rate = ctrl.landing_rates(leg_angle_rad, ctrl.time_to_touchdown_s(leg_angle_rad))[0]
        d.qpos[ids.qpos_hip] = leg_angle_rad - ctrl.retraction_offset_rad(rate)
        mujoco.mj_forward(m, d)

    def __getstate__(self) -> dict:
        state = self.__dict__.copy()
        del state["_warning_counts"]  # a view into the data's memory: rebuilt, not copied
        return state

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state)
        self._warning_counts = self.data.warning.number

    def state_is_finite(self) -> bool:
        # One reduction for both vectors (this runs every control period): any NaN or inf makes the sum so.
        return math.isfinite(float(self.data.qpos.sum()) + float(self.data.qvel.sum()))

    def has_unstable_warning(self) -> bool:
        # A live view of the warning counters (it follows the data), indexed once: this runs every period.
        return bool(self._warning_counts[_UNSTABLE_WARNING_INDICES].any())

    # --- one hop ------------------------------------------------------------------------------
    def run_hop(
        self,
        stiffness_n_per_m: float,
        touchdown_angle_rad: float,
        apex_height_error_m: float,
        frame_period_s: float | None = None,
        on_frame: Callable[[], None] | None = None,
    ) -> HopMeasurement:
        """Simulate from this apex to the next one with the given leg stiffness and touchdown angle.

        ``apex_height_error_m`` (target minus the current apex height) feeds the thrust law.
        ``on_frame`` is called every ``frame_period_s`` of simulated time (for video frames).
        """
        m, d, ids, ctrl, cfg = self.model, self.data, self.ids, self.controller, self.env_config
        qpos, qvel = d.qpos, d.qvel
        foot_xpos = d.geom_xpos[ids.foot_geom]
        foot_radius = float(m.geom_size[ids.foot_geom][0])
        gravity = self.hopper.gravity_m_per_s2
        n_period, period = self.steps_per_period, self.period_s
        result = HopMeasurement()
        ctrl.on_apex(stiffness_n_per_m, touchdown_angle_rad)
        self.liftoff.reset()
        phase = Phase.DESCENT
        start_time = float(d.time)
        next_frame = start_time if on_frame is not None and frame_period_s else math.inf
        touchdown_time = touchdown_foot_x = touchdown_leg_angle = 0.0
        stance_steps_without_contact = 0
        max_compression = peak_force = max_slip = 0.0
        opt = m.opt
        stance_dt, flight_dt = self.stance_timestep_s, self.flight_timestep_s
        next_update = -math.inf
        current_dt = float(opt.timestep)
        leg_q, pitch_q, hip_q, dof_z = ids.qpos_leg, ids.qpos_pitch, ids.qpos_hip, ids.dof_z
        liftoff, step = self.liftoff, mujoco.mj_step
        while True:
            stance = phase is Phase.COMPRESSION or phase is Phase.REBOUND
            # The stance laws (and the slow checks: slip, termination) run every control period;
            # flight updates also before each step taken singly near an event (the soft landing is
            # servoed every step).
            period_due = d.time >= next_update
            if period_due:
                next_update = float(d.time) + period - 0.5 * stance_dt
            if period_due or not stance:
                ctrl.update(phase)
            if stance:
                # Stance: contact and liftoff are read at every physics step, so a contact lost for
                # one step is seen (and counted) instead of being sampled at the end of a block. The
                # steps between two control updates run in this inner loop (the hot path).
                if current_dt != stance_dt:
                    opt.timestep = current_dt = stance_dt
                while True:
                    step(m, d)
                    self.physics_steps += 1
                    if d.time >= next_frame:
                        on_frame()
                        next_frame += frame_period_s
                    in_contact = d.ncon > 0
                    compression = float(qpos[leg_q])
                    if compression > max_compression:
                        max_compression = compression
                        if ctrl.spring_slack and compression >= 0.0:
                            ctrl.take_up_slack()
                    force = ctrl.leg_force_n()
                    if force > peak_force:
                        peak_force = force
                    if not in_contact:
                        stance_steps_without_contact += 1
                    elif period_due:
                        # Sliding only: a rolling sphere's centre travels foot_radius * (leg rotation).
                        rolled = foot_radius * (float(qpos[pitch_q] + qpos[hip_q]) - touchdown_leg_angle)
                        max_slip = max(max_slip, abs(float(foot_xpos[0]) - touchdown_foot_x - rolled))
                    if phase is Phase.COMPRESSION:
                        if max_compression > LOADED_COMPRESSION_M and hip_extension_rate(d, ids) > 0.0:
                            phase = Phase.REBOUND
                            ctrl.on_max_compression(apex_height_error_m)
                    else:
                        if ctrl.thrust_on != in_contact:
                            ctrl.set_thrust(in_contact)
                        # The extension rate only matters until the detector has seen the rebound.
                        extension_rate = 1.0 if liftoff.rebounding else hip_extension_rate(d, ids)
                        if liftoff.update(in_contact, max_compression, extension_rate, d, compression):
                            liftoff_time, liftoff_qpos, _ = liftoff.liftoff_state
                            # The confirming absence is the liftoff itself, not a dropout.
                            result.contact_dropouts = stance_steps_without_contact - liftoff.steps_without_contact
                            result.stance_time = liftoff_time - touchdown_time
                            result.liftoff_angle = float(liftoff_qpos[pitch_q] + liftoff_qpos[hip_q])
                            result.max_compression = max_compression
                            result.peak_leg_force = peak_force
                            result.thrust_force = ctrl.thrust_force_n
                            result.foot_slip = max_slip
                            ctrl.on_liftoff(float(liftoff_qpos[leg_q]), mechanical_energy(m, d))
                            phase = Phase.ASCENT
                    if max_slip > cfg.foot_slip_max_m:
                        result.foot_slip = max_slip
                        result.termination = "foot_slip"
                    if result.termination is None and period_due:
                        result.termination = self._termination(start_time)
                    if result.termination is not None:
                        return result
                    if phase is Phase.ASCENT or d.time >= next_update:
                        break
                    period_due = False
                continue

            # Flight: the flight step and a whole control period far from events, the stance step
            # (a few at a time) near them.
            nstep = 1
            if phase is Phase.DESCENT:
                clearance = foot_xpos[2] - foot_radius
                approach = abs(qvel[dof_z]) + abs(qvel[ids.dof_leg])
                far = clearance > approach * period * 1.5 + 0.002 and ctrl.landing_window_s is None
                if not far and clearance > approach * LANDING_UPDATE_S * 1.5 + 5e-4:
                    # The soft landing is servoed every LANDING_UPDATE_S, single steps at the floor.
                    nstep = max(1, round(LANDING_UPDATE_S / stance_dt))
            else:
                far = qvel[dof_z] > 1.5 * period * gravity
            if far:
                dt, nstep = flight_dt, n_period
            else:
                dt = stance_dt
            if current_dt != dt:
                opt.timestep = current_dt = dt
            step(m, d, nstep)
            self.physics_steps += nstep
            if d.time >= next_frame:
                on_frame()
                next_frame += frame_period_s

            if phase is Phase.DESCENT:
                if d.ncon > 0:
                    phase = Phase.COMPRESSION
                    touchdown_time = float(d.time)
                    touchdown_foot_x = float(foot_xpos[0])
                    result.touchdown_angle = -float(qpos[pitch_q] + qpos[hip_q])
                    result.touchdown_vertical_speed = float(qvel[dof_z])
                    touchdown_leg_angle = float(qpos[pitch_q] + qpos[hip_q])
                    stance_steps_without_contact = 0
                    ctrl.on_touchdown(apex_height_error_m)
                    next_update = -math.inf  # the stance laws take over at once
            elif qvel[dof_z] <= 0.0:  # ascent -> apex
                result.apex_height = float(qpos[ids.qpos_z])
                result.forward_speed = float(qvel[ids.dof_x])
                return result

            if result.termination is None and period_due:
                result.termination = self._termination(start_time)
            if result.termination is not None:
                return result

    def _termination(self, start_time: float) -> str | None:
        cfg, d, ids = self.env_config, self.data, self.ids
        if self.has_unstable_warning() or not self.state_is_finite():
            return "unstable"
        if d.qpos[ids.qpos_z] < cfg.fall_height_m:
            return "fall_height"
        if abs(d.qpos[ids.qpos_pitch]) > cfg.fall_pitch_rad:
            return "fall_pitch"
        if d.time - start_time > cfg.apex_time_cap_s:
            return "no_apex"
        return None
