"""One hop's record and what the compiled hop loop (:mod:`slip_env.hop_kernel`) works on: the loop's params,
the hop's state (its command, the loop's place and clock, the stance's running values and the measurements),
the command a hop starts from and the one bundle the loop takes, :class:`HopWorkspace`."""

from __future__ import annotations

import dataclasses
import math
from typing import NamedTuple

import numpy as np

from slip_env.controller import DESCENT
from slip_env.hop_record import MEASUREMENT_FIELDS, initial_values
from slip_env.mujoco_native import MujocoViews

# Where the kernel goes on when called (``resume``): the hop's start; the top of a control pass; the flight
# advance already planned; the stance steps; nowhere (the hop is over, a last frame was due).
RESUME_START, RESUME_TOP, RESUME_FLIGHT_ADVANCE, RESUME_STANCE, RESUME_FINISHED = 0, 1, 2, 3, 4

#: Fixed per env: the loop's step sizes and thresholds, and where the foot and its sensor are.
LOOP_PARAMS = np.dtype(
    [
        ("stance_timestep_s", "f8"),
        ("flight_timestep_s", "f8"),
        ("steps_per_period", "i8"),
        ("period_s", "f8"),
        ("landing_steps", "i8"),
        ("foot_geom", "i8"),
        ("foot_radius_m", "f8"),
        ("contact_sensor", "i8"),
        ("grf_sensor", "i8"),
        ("weight_n", "f8"),
        ("impact_window_s", "f8"),
        ("fall_height_m", "f8"),
        ("fall_pitch_rad", "f8"),
        ("foot_slip_max_m", "f8"),
        ("apex_time_cap_s", "f8"),
    ]
)

#: One hop: its command, the loop's place and clock, the stance's running values, and the
#: measurements (declared in :data:`slip_env.hop_record.MEASUREMENTS`, with their initial values;
#: ``termination`` a code of :data:`slip_env.hop_record.TERMINATION_NAMES`).
HOP_STATE = np.dtype(
    [
        # the command and the hop's inputs
        ("stiffness_n_per_m", "f8"),
        ("touchdown_angle_rad", "f8"),
        ("apex_height_error_m", "f8"),
        # the world (slip_env.disturbances): the floor's height this hop, and a push of the body
        # (impulse N s along x at the first step that starts at or after push_time_s; inf = none)
        ("ground_height_m", "f8"),
        ("push_time_s", "f8"),
        ("push_impulse_n_s", "f8"),
        # the loop
        ("resume", "i8"),
        ("phase", "i8"),
        ("period_due", "?"),
        ("pending_steps", "i8"),
        ("time_s", "f8"),
        ("start_time_s", "f8"),
        ("next_update_s", "f8"),
        ("current_timestep_s", "f8"),
        ("requested_timestep_s", "f8"),
        # the frame clock's next frame (MuJoCo's clock), set by the caller: the loop stops there
        ("next_frame_s", "f8"),
        ("physics_steps", "i8"),
        # the stance
        ("touchdown_time_s", "f8"),
        ("touchdown_foot_x_m", "f8"),
        ("stance_steps_without_contact", "i8"),
        ("running_max_compression_m", "f8"),
        ("running_peak_force_n", "f8"),
        ("running_max_slip_m", "f8"),
        # the hop's loads and work (slip_env.hop_loads), from the apex it started at
        ("start_x_m", "f8"),
        ("first_contact_time_s", "f8"),
        ("running_peak_vertical_grf_n", "f8"),
        ("running_peak_horizontal_grf_n", "f8"),
        ("running_impact_n", "f8"),
        ("running_vertical_impulse_n_s", "f8"),
        ("running_horizontal_impulse_n_s", "f8"),
        ("running_leg_positive_work_j", "f8"),
        ("running_leg_negative_work_j", "f8"),
        ("running_hip_positive_work_j", "f8"),
        ("running_hip_negative_work_j", "f8"),
        ("running_damping_work_j", "f8"),
        # the measurements
        *MEASUREMENT_FIELDS,
    ]
)


#: A hop record before the hop: every measurement at its initial value, every other field 0.
_INITIAL_HOP = initial_values(HOP_STATE)


@dataclasses.dataclass(frozen=True)
class HopCommand:
    """What one hop is asked to do: the leg stiffness and touchdown angle as the robot realises them, the apex
    height error the thrust law corrects (target - this apex's height), and a push of the world on the torso
    (``push_impulse_n_s``, signed along x, ``push_delay_s`` after this apex; inf = none)."""

    stiffness_n_per_m: float
    touchdown_angle_rad: float
    apex_height_error_m: float
    push_delay_s: float = math.inf
    push_impulse_n_s: float = 0.0


def start_hop(
    hop: np.ndarray,
    command: HopCommand,
    *,
    time_s: float,
    timestep_s: float,
    ground_height_m: float = 0.0,
    next_frame_s: float = math.inf,
) -> None:
    """Set the one-row :data:`HOP_STATE` array ``hop`` for the hop of ``command`` from the apex at ``time_s``
    (MuJoCo's clock) with the model at ``timestep_s``.

    ``ground_height_m``: where the floor is this hop (the caller has moved it there); falls and the apex height
    are measured from it. The loop stops for a frame once the clock reaches ``next_frame_s`` (inf = never; the
    caller sets the next one, :func:`slip_env.hop_kernel.hop_kernel`). The push is applied in the first physics
    step that starts at or after ``time_s + command.push_delay_s``."""
    hop[0] = _INITIAL_HOP
    h = hop[0]
    h["stiffness_n_per_m"] = float(command.stiffness_n_per_m)
    h["touchdown_angle_rad"] = float(command.touchdown_angle_rad)
    h["apex_height_error_m"] = float(command.apex_height_error_m)
    h["ground_height_m"] = ground_height_m
    h["push_time_s"] = time_s + command.push_delay_s
    h["push_impulse_n_s"] = float(command.push_impulse_n_s)
    h["resume"] = RESUME_START
    h["phase"] = DESCENT
    h["time_s"] = h["start_time_s"] = time_s
    h["next_update_s"] = -math.inf
    h["current_timestep_s"] = timestep_s
    h["next_frame_s"] = next_frame_s


def start_hop_positional(
    hop: np.ndarray,
    stiffness_n_per_m: float,
    touchdown_angle_rad: float,
    apex_height_error_m: float,
    time_s: float,
    timestep_s: float,
    frame_period_s: float | None,
    ground_height_m: float = 0.0,
    push_time_s: float = math.inf,
    push_impulse_n_s: float = 0.0,
) -> None:
    """:func:`start_hop` with the positional arguments of 0.5 (``slip_env.hop_kernel.start_hop``, deprecated):
    a ``frame_period_s`` asks for a first frame at once, the caller moves ``next_frame_s`` on from there."""
    command = HopCommand(stiffness_n_per_m, touchdown_angle_rad, apex_height_error_m, push_time_s - time_s,
                         push_impulse_n_s)
    start_hop(hop, command, time_s=time_s, timestep_s=timestep_s, ground_height_m=ground_height_m,
              next_frame_s=time_s if frame_period_s else math.inf)
    hop[0]["push_time_s"] = push_time_s  # as given, not rounded through the delay


class HopWorkspace(NamedTuple):
    """Everything the compiled hop loop reads and writes, one bundle: records (one-row arrays' rows, so the
    loop's writes are the caller's), the liftoff state's copies and the MuJoCo views."""

    #: The controller's params (:data:`slip_env.controller.records.CONTROLLER_PARAMS`), ``p`` in the laws.
    params: np.void
    #: The loop's params (:data:`LOOP_PARAMS`).
    loop: np.void
    #: The controller's state (:data:`slip_env.controller.records.CONTROLLER_STATE`), ``c`` in the laws.
    controller: np.void
    #: The hop (:data:`HOP_STATE`).
    hop: np.void
    #: The liftoff detector's state (:data:`slip_env.liftoff.LIFTOFF_STATE`) ...
    liftoff: np.void
    #: ... and the state of the liftoff's first step without contact.
    liftoff_qpos: np.ndarray
    liftoff_qvel: np.ndarray
    #: The model and data (:class:`slip_env.mujoco_native.MujocoViews`), ``v`` in the laws.
    views: MujocoViews
