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


@dataclasses.dataclass(slots=True)
class _HopState:
    """The running state of one hop that :meth:`HopSimulator.run_hop`'s phase handlers share."""

    result: HopMeasurement
    apex_height_error_m: float
    start_time: float
    frame_period_s: float | None
    on_frame: Callable[[], None] | None
    next_frame: float
    current_dt: float
    phase: Phase = Phase.DESCENT
    next_update: float = -math.inf
    touchdown_time: float = 0.0
    touchdown_foot_x: float = 0.0
    touchdown_leg_angle: float = 0.0
    stance_steps_without_contact: int = 0
    max_compression: float = 0.0
    peak_force: float = 0.0
    max_slip: float = 0.0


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

        The loop is a phase state machine: each pass runs the controller when due, then hands over to
        the handler of the phase (:meth:`_stance_period`, :meth:`_flight_steps`), which returns True
        once the hop is over (the next apex or a termination).
        """
        d, ctrl = self.data, self.controller
        ctrl.on_apex(stiffness_n_per_m, touchdown_angle_rad)
        self.liftoff.reset()
        start_time = float(d.time)
        hop = _HopState(
            result=HopMeasurement(),
            apex_height_error_m=apex_height_error_m,
            start_time=start_time,
            frame_period_s=frame_period_s,
            on_frame=on_frame,
            next_frame=start_time if on_frame is not None and frame_period_s else math.inf,
            current_dt=float(self.model.opt.timestep),
        )
        period, stance_dt = self.period_s, self.stance_timestep_s
        while True:
            stance = hop.phase is Phase.COMPRESSION or hop.phase is Phase.REBOUND
            # The stance laws (and the slow checks: slip, termination) run every control period;
            # flight updates also before each step taken singly near an event (the soft landing is
            # servoed every step).
            period_due = d.time >= hop.next_update
            if period_due:
                hop.next_update = float(d.time) + period - 0.5 * stance_dt
            if period_due or not stance:
                ctrl.update(hop.phase)
            done = self._stance_period(hop, period_due) if stance else self._flight_steps(hop, period_due)
            if done:
                return hop.result

    def _stance_period(self, hop: _HopState, period_due: bool) -> bool:
        """Stance: step until the next control update, liftoff or a termination; True = the hop is over.

        Contact and liftoff are read at every physics step, so a contact lost for one step is seen (and
        counted) instead of being sampled at the end of a block. This inner loop is the hot path: the
        hop's running values are kept in locals and written back on leaving.
        """
        m, d, ids, ctrl, cfg = self.model, self.data, self.ids, self.controller, self.env_config
        qpos = d.qpos
        foot_xpos = d.geom_xpos[ids.foot_geom]
        foot_radius = float(m.geom_size[ids.foot_geom][0])
        leg_q, pitch_q, hip_q = ids.qpos_leg, ids.qpos_pitch, ids.qpos_hip
        liftoff, step, result = self.liftoff, mujoco.mj_step, hop.result
        stance_dt = self.stance_timestep_s
        if hop.current_dt != stance_dt:
            m.opt.timestep = hop.current_dt = stance_dt
        phase, next_update = hop.phase, hop.next_update
        max_compression, peak_force, max_slip = hop.max_compression, hop.peak_force, hop.max_slip
        steps_without_contact = hop.stance_steps_without_contact
        try:
            while True:
                step(m, d)
                self.physics_steps += 1
                if d.time >= hop.next_frame:
                    hop.on_frame()
                    hop.next_frame += hop.frame_period_s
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
                    steps_without_contact += 1
                elif period_due:
                    # Sliding only: a rolling sphere's centre travels foot_radius * (leg rotation).
                    rolled = foot_radius * (float(qpos[pitch_q] + qpos[hip_q]) - hop.touchdown_leg_angle)
                    max_slip = max(max_slip, abs(float(foot_xpos[0]) - hop.touchdown_foot_x - rolled))
                if phase is Phase.COMPRESSION:
                    if max_compression > LOADED_COMPRESSION_M and hip_extension_rate(d, ids) > 0.0:
                        phase = Phase.REBOUND
                        ctrl.on_max_compression(hop.apex_height_error_m)
                else:
                    if ctrl.thrust_on != in_contact:
                        ctrl.set_thrust(in_contact)
                    # The extension rate only matters until the detector has seen the rebound.
                    extension_rate = 1.0 if liftoff.rebounding else hip_extension_rate(d, ids)
                    if liftoff.update(in_contact, max_compression, extension_rate, d, compression):
                        self._on_liftoff(hop, steps_without_contact, max_compression, peak_force, max_slip)
                        phase = Phase.ASCENT
                if max_slip > cfg.foot_slip_max_m:
                    result.foot_slip = max_slip
                    result.termination = "foot_slip"
                if result.termination is None and period_due:
                    result.termination = self._termination(hop.start_time)
                if result.termination is not None:
                    return True
                if phase is Phase.ASCENT or d.time >= next_update:
                    return False
                period_due = False
        finally:
            hop.phase = phase
            hop.max_compression, hop.peak_force, hop.max_slip = max_compression, peak_force, max_slip
            hop.stance_steps_without_contact = steps_without_contact

    def _on_liftoff(
        self, hop: _HopState, steps_without_contact: int, max_compression: float, peak_force: float, max_slip: float
    ) -> None:
        """Record the stance in the hop's result at the liftoff the detector confirmed."""
        result, ids = hop.result, self.ids
        liftoff_time, liftoff_qpos, _ = self.liftoff.liftoff_state
        # The confirming absence is the liftoff itself, not a dropout.
        result.contact_dropouts = steps_without_contact - self.liftoff.steps_without_contact
        result.stance_time = liftoff_time - hop.touchdown_time
        result.liftoff_angle = float(liftoff_qpos[ids.qpos_pitch] + liftoff_qpos[ids.qpos_hip])
        result.max_compression = max_compression
        result.peak_leg_force = peak_force
        result.thrust_force = self.controller.thrust_force_n
        result.foot_slip = max_slip
        self.controller.on_liftoff(float(liftoff_qpos[ids.qpos_leg]), mechanical_energy(self.model, self.data))

    def _flight_step_size(self, phase: Phase) -> tuple[float, int]:
        """``(timestep s, steps)`` of the next flight advance: a whole control period at the flight step
        far from any event, the stance step (a few at a time) near touchdown, the landing and the apex."""
        qvel, ids, period = self.data.qvel, self.ids, self.period_s
        stance_dt = self.stance_timestep_s
        nstep = 1
        if phase is Phase.DESCENT:
            foot_radius = float(self.model.geom_size[ids.foot_geom][0])
            clearance = self.data.geom_xpos[ids.foot_geom][2] - foot_radius
            approach = abs(qvel[ids.dof_z]) + abs(qvel[ids.dof_leg])
            far = clearance > approach * period * 1.5 + 0.002 and self.controller.landing_window_s is None
            if not far and clearance > approach * LANDING_UPDATE_S * 1.5 + 5e-4:
                # The soft landing is servoed every LANDING_UPDATE_S, single steps at the floor.
                nstep = max(1, round(LANDING_UPDATE_S / stance_dt))
        else:
            far = qvel[ids.dof_z] > 1.5 * period * self.hopper.gravity_m_per_s2
        if far:
            return self.flight_timestep_s, self.steps_per_period
        return stance_dt, nstep

    def _flight_steps(self, hop: _HopState, period_due: bool) -> bool:
        """Flight: one advance (:meth:`_flight_step_size`), then touchdown, apex or termination; True = over."""
        m, d, ids = self.model, self.data, self.ids
        dt, nstep = self._flight_step_size(hop.phase)
        if hop.current_dt != dt:
            m.opt.timestep = hop.current_dt = dt
        mujoco.mj_step(m, d, nstep)
        self.physics_steps += nstep
        if d.time >= hop.next_frame:
            hop.on_frame()
            hop.next_frame += hop.frame_period_s
        result = hop.result
        if hop.phase is Phase.DESCENT:
            if d.ncon > 0:
                self._on_touchdown(hop)
        elif d.qvel[ids.dof_z] <= 0.0:  # ascent -> apex
            result.apex_height = float(d.qpos[ids.qpos_z])
            result.forward_speed = float(d.qvel[ids.dof_x])
            return True
        if result.termination is None and period_due:
            result.termination = self._termination(hop.start_time)
        return result.termination is not None

    def _on_touchdown(self, hop: _HopState) -> None:
        """Enter stance: record the touchdown and hand over to the stance laws at once."""
        d, ids = self.data, self.ids
        qpos = d.qpos
        hop.phase = Phase.COMPRESSION
        hop.touchdown_time = float(d.time)
        hop.touchdown_foot_x = float(d.geom_xpos[ids.foot_geom][0])
        hop.result.touchdown_angle = -float(qpos[ids.qpos_pitch] + qpos[ids.qpos_hip])
        hop.result.touchdown_vertical_speed = float(d.qvel[ids.dof_z])
        hop.touchdown_leg_angle = float(qpos[ids.qpos_pitch] + qpos[ids.qpos_hip])
        hop.stance_steps_without_contact = 0
        self.controller.on_touchdown(hop.apex_height_error_m)
        hop.next_update = -math.inf  # the stance laws take over at once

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
