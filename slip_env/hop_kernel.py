"""The compiled physics loop of one hop, apex to apex: MuJoCo steps, events, measurements.

:func:`hop_kernel` steps MuJoCo (its C ``mj_step``, ``slip_env.mujoco_native``) and runs the
three-part controller's laws (:mod:`slip_env.controller`) without coming back to Python until the
hop is over, a video frame is due, or the next steps need another timestep (``m.opt.timestep`` is a
struct field the compiled code cannot reach; a hop changes it at a handful of phase boundaries).
It returns a code saying which (:data:`HOP_DONE`, :data:`HOP_FRAME`, :data:`HOP_SET_TIMESTEP`);
the hop's whole state is in a :data:`~slip_env.hop_state.HOP_STATE` record, so the caller does what the
code asks and calls it again, and it resumes where it stopped (``resume``). Everything the loop reads and
writes comes in one bundle, a :class:`~slip_env.hop_state.HopWorkspace` (:mod:`slip_env.hop_state`, with
:func:`~slip_env.hop_state.start_hop`).

Steps: far from any event the loop advances one control period at ``flight_timestep_s`` (``nstep``
physics steps); near touchdown (the foot closer to the floor than it can travel in a period), during
the soft landing (a few steps per update), in stance (every step, so that contact, dropouts and
liftoff are seen at every step) and before the apex (the ballistic time to it under
:data:`LOOKAHEAD_INTERVALS` periods) it steps at ``timestep_s``. Events are therefore located to one stance
step; the slow checks (slip, termination) run once per control period. Contact is the foot's contact
sensor (the contacts MuJoCo found in the step, as ``d.ncon`` counts them: the foot and the floor are the
only colliding geoms).
The clock is kept here as MuJoCo keeps ``d.time`` (``time += timestep`` each step).
"""

from __future__ import annotations

import math

from numba import njit

from slip_common.deprecation import moved_names
from slip_env import controller as law
from slip_env import hop_loads, hop_record, hop_state, liftoff, mujoco_native
from slip_env.controller import ASCENT, COMPRESSION, DESCENT, LOADED_COMPRESSION_M, REBOUND
from slip_env.controller.numerics import SOURCES as LAW_SOURCES
from slip_env.hop_loads import accumulate_loads, record_hop_work, record_stance_loads, reset_loads
from slip_env.hop_record import TERMINATION_CODES
from slip_env.hop_state import (
    RESUME_FINISHED,
    RESUME_FLIGHT_ADVANCE,
    RESUME_STANCE,
    RESUME_START,
    RESUME_TOP,
    HopWorkspace,
)
from slip_env.liftoff import liftoff_reset, liftoff_update
from slip_env.mujoco_native import MujocoViews, mj_step
from slip_model.numba_cache import drop_stale_cache

#: Update interval of the soft-landing servo in the last ``landing_window_s`` before touchdown, s.
LANDING_UPDATE_S = 1e-4
#: The flight advances a whole control period (and the soft landing one :data:`LANDING_UPDATE_S`) while the
#: foot is farther from the floor than it can close in this many of them, and, in the ascent, while the
#: ballistic time to the apex is longer: an event is then at least that far off.
LOOKAHEAD_INTERVALS = 1.5
#: ... plus this clearance (m) for a whole control period at the flight step ...
FAR_CLEARANCE_MARGIN_M = 0.002
#: ... and this one (m) for a soft-landing update of several stance steps; nearer, single steps.
LANDING_CLEARANCE_MARGIN_M = 5e-4
#: The next control update is due this many stance steps before a whole period is over, so that the clock's
#: rounding cannot push it a step late.
UPDATE_EARLY_STEPS = 0.5

#: Kernel return code: the hop is over.
HOP_DONE = 0
#: Kernel return code: a frame is due (render, then call again).
HOP_FRAME = 1
#: Kernel return code: set ``m.opt.timestep`` to the record's ``requested_timestep_s``, then call again.
HOP_SET_TIMESTEP = 2

#: The hop's ``termination`` codes: none ...
NO_TERMINATION = 0
#: ... and each termination's (the names by code: :data:`slip_env.hop_record.TERMINATION_NAMES`).
UNSTABLE, FALL_HEIGHT, FALL_PITCH, NO_APEX, FOOT_SLIP = (
    TERMINATION_CODES[name] for name in ("unstable", "fall_height", "fall_pitch", "no_apex", "foot_slip")
)

@njit(cache=True)
def has_unstable_warning(v: MujocoViews) -> bool:
    """Whether MuJoCo has flagged an unstable or overflowing state (``v.unstable_warning_indices``: this
    MuJoCo version's numbering, read at run time)."""
    for index in v.unstable_warning_indices:  # noqa: SIM110 (a loop compiles; any() over a generator may not)
        if v.warning_counts[index] > 0:
            return True
    return False


@njit(cache=True)
def state_is_finite(v: MujocoViews) -> bool:
    """Whether every position and velocity is finite (one reduction: any NaN or inf makes the sum so)."""
    return math.isfinite(v.qpos.sum() + v.qvel.sum())


@njit(cache=True)
def blown_up(v: MujocoViews) -> bool:
    """Whether the state is beyond use: a MuJoCo instability warning or a non-finite position or velocity."""
    return has_unstable_warning(v) or not state_is_finite(v)


@njit(cache=True)
def termination(p, lp, h, v: MujocoViews) -> int:
    """The hop's termination code now (:data:`NO_TERMINATION` while it may go on)."""
    if blown_up(v):
        return UNSTABLE
    if v.qpos[p.qpos_z] - h.ground_height_m < lp.fall_height_m:
        return FALL_HEIGHT
    if abs(v.qpos[p.qpos_pitch]) > lp.fall_pitch_rad:
        return FALL_PITCH
    if h.time_s - h.start_time_s > lp.apex_time_cap_s:
        return NO_APEX
    return NO_TERMINATION


@njit(cache=True)
def _in_contact(lp, v: MujocoViews) -> bool:
    return v.sensordata[lp.contact_sensor] > 0.0


@njit(cache=True)
def _step(p, lp, h, v: MujocoViews, steps: int) -> None:
    """``steps`` physics steps at the model's timestep, the clock kept as MuJoCo keeps ``d.time``; each
    step's forces and work are added to the hop's loads (:func:`slip_env.hop_loads.accumulate_loads`).

    A push due (:func:`~slip_env.hop_state.start_hop`) is applied within one step, whatever the step size: a force of
    ``impulse / dt`` on the torso for exactly that step of known ``dt``, then zero again.
    """
    dt = h.current_timestep_s
    for _ in range(steps):
        if h.time_s >= h.push_time_s and h.push_applied_time_s == math.inf:
            v.xfrc_applied[p.torso_body, 0] = h.push_impulse_n_s / dt
            mj_step(v.model_address, v.data_address)
            v.xfrc_applied[p.torso_body, 0] = 0.0
            h.push_applied_time_s = h.time_s
            h.push_applied_impulse_n_s = h.push_impulse_n_s
        else:
            mj_step(v.model_address, v.data_address)
        accumulate_loads(p, lp, h, v, dt, h.time_s)
        h.time_s += dt
    h.physics_steps += steps


@njit(cache=True)
def flight_step_size(w: HopWorkspace) -> tuple[float, int]:
    """``(timestep s, steps)`` of the next flight advance: a whole control period at the flight step
    far from any event, the stance step (a few at a time) near touchdown, the landing and the apex."""
    p, lp, c, h, v = w.params, w.loop, w.controller, w.hop, w.views
    qvel, period = v.qvel, lp.period_s
    nstep = 1
    if h.phase == DESCENT:
        clearance = v.geom_xpos[lp.foot_geom, 2] - lp.foot_radius_m - h.ground_height_m
        approach = abs(qvel[p.dof_z]) + abs(qvel[p.dof_leg])
        far = clearance > approach * period * LOOKAHEAD_INTERVALS + FAR_CLEARANCE_MARGIN_M and math.isnan(
            c.landing_window_s
        )
        if not far and clearance > approach * LANDING_UPDATE_S * LOOKAHEAD_INTERVALS + LANDING_CLEARANCE_MARGIN_M:
            # The soft landing is servoed every LANDING_UPDATE_S, single steps at the floor.
            nstep = lp.landing_steps
    else:
        far = qvel[p.dof_z] > LOOKAHEAD_INTERVALS * period * p.gravity_m_per_s2
    if far:
        return lp.flight_timestep_s, lp.steps_per_period
    return lp.stance_timestep_s, nstep


@njit(cache=True)
def record_touchdown(w: HopWorkspace) -> None:
    """Enter stance: record the touchdown (time, foot, leg angle, vertical speed, timing error) and hand over
    to the stance laws at once."""
    p, lp, c, h, v = w.params, w.loop, w.controller, w.hop, w.views
    h.phase = COMPRESSION
    h.touchdown_time_s = h.time_s
    h.touchdown_foot_x_m = v.geom_xpos[lp.foot_geom, 0]
    # The measurement is the magnitude behind the vertical (hop_record); the leg angle is its negative.
    h.touchdown_angle_measured_rad = -law.leg_angle_rad(p, v.qpos)
    h.touchdown_vertical_speed_m_per_s = v.qvel[p.dof_z]
    # + = later than the controller planned: the time since the predicted instant passed, or minus
    # the time still predicted when the foot met the floor early.
    if math.isnan(c.late_since_s):
        h.touchdown_timing_error_s = -law.time_to_touchdown_s(p, c, v, c.swing_target_rad)
    else:
        h.touchdown_timing_error_s = h.time_s - c.late_since_s
    h.stance_steps_without_contact = 0
    law.on_touchdown(p, c, v, h.apex_height_error_m)
    h.ground_estimate_m = c.ground_estimate_m
    h.next_update_s = -math.inf  # the stance laws take over at once


@njit(cache=True)
def flight_advance(w: HopWorkspace) -> bool:
    """Flight: the planned advance, then touchdown, apex or termination; True = the hop is over."""
    p, lp, h, v = w.params, w.loop, w.hop, w.views
    _step(p, lp, h, v, h.pending_steps)
    if h.phase == DESCENT:
        if _in_contact(lp, v):
            record_touchdown(w)
    elif v.qvel[p.dof_z] <= 0.0:  # ascent -> apex
        h.apex_height_m = v.qpos[p.qpos_z] - h.ground_height_m
        h.forward_speed_m_per_s = v.qvel[p.dof_x]
        # The slow checks run once a period; a state that blew up since the last one must not be handed
        # back as an apex (its observation would overflow float32).
        if h.termination == NO_TERMINATION and blown_up(v):
            h.termination = UNSTABLE
        if h.termination == NO_TERMINATION:
            record_hop_work(p, lp, h, v)
        return True
    if h.termination == NO_TERMINATION and h.period_due:
        h.termination = termination(p, lp, h, v)
    return h.termination != NO_TERMINATION


@njit(cache=True)
def record_liftoff(w: HopWorkspace) -> None:
    """Record the stance in the hop's measurements at the liftoff the detector confirmed (its time and the
    state of its first step without contact), then hand the liftoff to the controller."""
    p, lp, c, h, v, detector = w.params, w.loop, w.controller, w.hop, w.views, w.liftoff
    liftoff_qpos = w.liftoff_qpos
    # The confirming absence is the liftoff itself, not a dropout.
    h.contact_dropouts = h.stance_steps_without_contact - detector.steps_without_contact
    h.stance_time_s = detector.liftoff_time_s - h.touchdown_time_s
    record_stance_loads(lp, h)
    h.liftoff_angle_rad = law.leg_angle_rad(p, liftoff_qpos)
    h.max_compression_m = h.running_max_compression_m
    h.peak_leg_force_n = h.running_peak_force_n
    h.thrust_force_n = c.thrust_force_n
    h.foot_slip_m = h.running_max_slip_m
    law.on_liftoff(p, c, v, liftoff_qpos[p.qpos_leg], law.liftoff_energy_j(p, c, v))


# What one stance step ends in: go on stepping; back to the top of the loop (a control update is
# due, or the stance is over); the hop is over.
_STANCE_GOES_ON, _STANCE_PASS_OVER, _STANCE_HOP_OVER = 0, 1, 2


@njit(cache=True)
def stance_step(w: HopWorkspace) -> int:
    """One stance physics step and its bookkeeping: contact, compression, force, slip, the phase
    events (maximum compression, thrust on and off, liftoff) and the checks; a ``_STANCE_*`` code."""
    p, lp, c, h, v, detector = w.params, w.loop, w.controller, w.hop, w.views, w.liftoff
    _step(p, lp, h, v, 1)
    qpos = v.qpos
    in_contact = _in_contact(lp, v)
    compression = qpos[p.qpos_leg]
    if compression > h.running_max_compression_m:
        h.running_max_compression_m = compression
        if c.spring_slack and compression >= 0.0:
            law.take_up_slack(p, c, v)
    force = law.leg_force_n(p, c, v)
    if force > h.running_peak_force_n:
        h.running_peak_force_n = force
    if not in_contact:
        h.stance_steps_without_contact += 1
    elif h.period_due:
        # Sliding only: a rolling sphere's centre travels foot_radius * (leg rotation since the touchdown).
        rolled = lp.foot_radius_m * (law.leg_angle_rad(p, qpos) + h.touchdown_angle_measured_rad)
        slip = abs(v.geom_xpos[lp.foot_geom, 0] - h.touchdown_foot_x_m - rolled)
        h.running_max_slip_m = law.py_max(h.running_max_slip_m, slip)
    if h.phase == COMPRESSION:
        if h.running_max_compression_m > LOADED_COMPRESSION_M and law.hip_extension_rate(p, v) > 0.0:
            h.phase = REBOUND
            law.on_max_compression(p, c, v)
    else:
        if c.thrust_on != in_contact:
            law.set_thrust(p, c, v, in_contact)
        # The extension rate only matters until the detector has seen the rebound.
        extension_rate = 1.0 if detector.rebounding else law.hip_extension_rate(p, v)
        if liftoff_update(
            detector,
            in_contact,
            h.running_max_compression_m,
            extension_rate,
            compression,
            h.time_s,
            qpos,
            v.qvel,
            w.liftoff_qpos,
            w.liftoff_qvel,
        ):
            record_liftoff(w)
            h.phase = ASCENT
    if h.running_max_slip_m > lp.foot_slip_max_m:
        h.foot_slip_m = h.running_max_slip_m
        h.termination = FOOT_SLIP
    if h.termination == NO_TERMINATION and h.period_due:
        h.termination = termination(p, lp, h, v)
    h.period_due = False
    if h.termination != NO_TERMINATION:
        return _STANCE_HOP_OVER
    if h.phase == ASCENT or h.time_s >= h.next_update_s:
        return _STANCE_PASS_OVER
    return _STANCE_GOES_ON


@njit(cache=True)
def _control_pass(w: HopWorkspace) -> bool:
    """The top of the loop: the controller when due, then the next advance planned (``resume``); True if that
    advance needs another timestep (``requested_timestep_s``)."""
    p, lp, c, h, v = w.params, w.loop, w.controller, w.hop, w.views
    stance = h.phase == COMPRESSION or h.phase == REBOUND
    period_due = h.time_s >= h.next_update_s
    if period_due:
        h.next_update_s = h.time_s + lp.period_s - UPDATE_EARLY_STEPS * lp.stance_timestep_s
    if period_due or not stance:
        law.update(p, c, v, h.phase, h.time_s)
    h.period_due = period_due
    if stance:
        timestep = lp.stance_timestep_s
        h.resume = RESUME_STANCE
    else:
        timestep, h.pending_steps = flight_step_size(w)
        h.resume = RESUME_FLIGHT_ADVANCE
    if h.current_timestep_s != timestep:
        h.requested_timestep_s = timestep
        return True
    return False


@njit(cache=True)
def _frame_due(h) -> bool:
    """Whether the frame clock's next frame is due (the caller moves the clock on)."""
    return h.time_s >= h.next_frame_s


@njit(cache=True)
def hop_kernel(w: HopWorkspace) -> int:
    """Run the hop of the :data:`~slip_env.hop_state.HOP_STATE` record ``w.hop``
    (:func:`~slip_env.hop_state.start_hop`) until it is over or the
    caller is needed; returns :data:`HOP_DONE`, :data:`HOP_FRAME` or :data:`HOP_SET_TIMESTEP`.

    Each pass of the loop runs the controller when due (the stance laws and the slow checks every
    control period; the flight laws before every advance, the soft landing being servoed every few
    steps), then the flight advance or the stance steps up to the next update. A frame is due once the clock
    has reached ``next_frame_s``, after an advance: the caller renders, sets the next one and calls again.
    """
    h = w.hop
    if h.resume == RESUME_START:
        law.on_apex(w.params, w.controller, w.views, h.stiffness_n_per_m, h.touchdown_angle_rad)
        liftoff_reset(w.liftoff)
        reset_loads(w.params, h, w.views)
        h.resume = RESUME_TOP
    while True:
        if h.resume == RESUME_TOP:
            if _control_pass(w):
                return HOP_SET_TIMESTEP
        elif h.resume == RESUME_FLIGHT_ADVANCE:
            over = flight_advance(w)
            h.resume = RESUME_FINISHED if over else RESUME_TOP
            if _frame_due(h):
                return HOP_FRAME
            if over:
                return HOP_DONE
        elif h.resume == RESUME_STANCE:
            outcome = stance_step(w)
            if outcome == _STANCE_HOP_OVER:
                h.resume = RESUME_FINISHED
            elif outcome == _STANCE_PASS_OVER:
                h.resume = RESUME_TOP
            if _frame_due(h):
                return HOP_FRAME
            if outcome == _STANCE_HOP_OVER:
                return HOP_DONE
        else:
            return HOP_DONE


# The loop calls the controller's compiled laws, the liftoff rule and MuJoCo, and takes its termination codes
# from hop_record: its cache follows those files and MuJoCo's version.
drop_stale_cache(
    globals(),
    depends_on=[*LAW_SOURCES, liftoff.__file__, hop_record.__file__, hop_loads.__file__, hop_state.__file__],
    key=mujoco_native.CACHE_KEY,
)

#: The hop's record and its start moved to slip_env.hop_state: the old names warn (slip_common.deprecation).
__getattr__ = moved_names(
    __name__,
    {"HOP_STATE": "slip_env.hop_state", "LOOP_PARAMS": "slip_env.hop_state",
     "start_hop": "slip_env.hop_state:start_hop_positional"},
)
