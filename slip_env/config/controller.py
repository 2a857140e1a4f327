"""Section ``controller`` of ``configs/hopper.yaml``: the in-hop controller's gains and limits,
:class:`ControllerConfig` (every numeric field is a field of the laws' params, by its name:
:mod:`slip_env.controller.records`)."""

from __future__ import annotations

import dataclasses
import math

from slip_common.config import Bounds, check_range, require
from slip_model.params import Flag, Real, Text, parameters

#: The stance laws of the apex height (``ControllerConfig.apex_law``): ``"energy"``, the whole-body energy
#: balance of the push; ``"predicted"``, the push (or hold-back) whose predicted liftoff gives the target apex.
APEX_LAWS: tuple[str, ...] = ("energy", "predicted")

#: The physical range of each numeric :class:`ControllerConfig` key, as :data:`~slip_env.config.hopper.HOPPER_BOUNDS`.
CONTROLLER_BOUNDS: Bounds = {
    "control_period_s": (1e-5, 0.05, False),
    "swing_kp_n_m_per_rad": (0.0, 1e6, True),
    "swing_kd_n_m_s_per_rad": (0.0, 1e5, True),
    "swing_torque_max_n_m": (0.0, 1e5, True),
    "retraction_speed_ratio": (0.0, 10.0, False),
    "retraction_offset_max_rad": (0.0, math.pi / 2, False),
    "retraction_time_s": (0.0, 1.0, True),
    "pitch_kp_n_m_per_rad": (0.0, 1e6, True),
    "pitch_kd_n_m_s_per_rad": (0.0, 1e5, True),
    "pitch_torque_max_n_m": (0.0, 1e5, True),
    "leg_servo_kp_n_per_m": (0.0, 1e7, True),
    "leg_servo_damping_ratio": (0.0, 100.0, True),
    "leg_retraction_m": (0.0, 1.0, True),
    "leg_extension_lead_s": (0.0, 1.0, True),
    "landing_window_s": (0.0, 0.2, True),
    "landing_speed_ratio": (0.0, 2.0, False),
    "landing_late_speed_ratio": (0.0, 1.0, False),
    "landing_release_height_m": (0.0, 0.01, False),
    "retraction_late_speed_ratio": (0.0, 2.0, False),
    "traction_margin_rad": (0.0, 0.6, False),
    "ground_estimate_deadband_m": (0.0, 0.1, False),
    "thrust_height_gain": (0.0, 100.0, False),
    "thrust_max_n": (0.0, 1e5, True),
    "thrust_pull_max_fraction": (0.0, 0.95, False),
}


@parameters
class ControllerConfig:
    """Gains of the in-hop three-part controller (see :mod:`slip_env.controller`).

    Hip gains act on the absolute leg angle (body pitch + hip angle) in flight and on body pitch in
    stance; the leg servo acts on the prismatic joint in flight only.
    """

    control_period_s: Real = 1e-3
    """How often the laws run (s); the hip torque is held in between (a zero-order hold)."""
    swing_kp_n_m_per_rad: Real = 300.0
    """Flight: the swing's hold on the leg angle, stiffness (N m/rad) ..."""
    swing_kd_n_m_s_per_rad: Real = 20.0
    """... and damping (N m s/rad)."""
    swing_torque_max_n_m: Real = 250.0
    """Flight: the hip torque's limit (N m)."""
    retraction_speed_ratio: Real = 1.0
    """The leg's backward rotation at touchdown, of the rate that stills the foot (1: zero ground speed)."""
    retraction_offset_max_rad: Real = 0.45
    """The leg waits at most this far ahead of the touchdown angle before it retracts (rad)."""
    retraction_time_s: Real = 0.06
    """The retraction's nominal run-up (s): the wait is half the angle swept at the retraction rate in it."""
    pitch_kp_n_m_per_rad: Real = 300.0
    """Stance: the attitude law's gain on ``pitch - pitch_0`` (N m/rad) ..."""
    pitch_kd_n_m_s_per_rad: Real = 100.0
    """... and on the angular momentum over the body's inertia, ``H / I_body`` (N m s/rad)."""
    pitch_torque_max_n_m: Real = 200.0
    """Stance: the hip torque's limit (N m), within the friction limit."""
    leg_servo_kp_n_per_m: Real = 2e5
    """Flight: the leg servo's stiffness on the compression (N/m) ..."""
    leg_servo_damping_ratio: Real = 1.0
    """... and its damping ratio at the shank's mass."""
    leg_retraction_m: Real = 0.1
    """The compression the flight servo holds the retracted leg at, from the liftoff on (m)."""
    leg_extension_lead_s: Real = 0.06
    """The leg extends to rest length this long before the predicted touchdown (s)."""
    landing_window_s: Real = 0.03
    """The soft landing's longest window (s): the foot is brought to rest relative to the floor within it."""
    landing_late_speed_ratio: Real = 0.9
    """Past the predicted touchdown the leg shortens at this fraction of the hip's approach, so the foot comes down."""
    landing_release_height_m: Real = 1e-4
    """The landing servo lets the shank go this close above the estimated floor (m)."""
    landing_speed_ratio: Real = 1.0
    """The soft landing's shortening rate at touchdown, of the hip's approach speed."""
    retraction_late_speed_ratio: Real = 0.0
    """Past a predicted touchdown that has not come, the leg rotates at this fraction of the foot-stilling rate."""
    traction_margin_rad: Real = 0.2
    """A compressing leg beyond the friction cone, its foot ahead: the ground force is leaned this far inside (rad)."""
    ground_estimate_deadband_m: Real = 3e-3
    """The floor estimate moves only for a footfall farther than this from it (m): still on flat ground."""
    thrust_height_gain: Real = 1.0
    """The push (or the compression's brake) corrects this fraction of the apex height error, as ``M g`` work."""
    thrust_max_n: Real = 6000.0
    """The push's (and the brake's) limit along the leg (N): a 2 cm floor's unplanned landings at 13-15 m/s
    need it (docs/design.md, "The apex target rises with speed")."""
    apex_law: Text = "predicted"
    """The rebound's law of the apex height (one of :data:`~slip_env.config.controller.APEX_LAWS`): ``"energy"``
    balances the whole robot's mechanical energy; ``"predicted"`` solves for the push, or hold-back of at most
    ``thrust_pull_max_fraction`` of the spring's force, whose predicted liftoff reaches the target apex over the
    floor of this landing
    (docs/design.md, "The apex")."""
    thrust_pull_max_fraction: Real = 0.5
    """``apex_law: predicted``: the rebound may hold back at most this fraction of the spring's force; the
    hold-back follows the leg's passive force (spring and damping) step by step, so the foot stays down."""
    ground_preview: Flag = False
    """Privileged, for reference measurements only: plan each landing on its true floor (MuJoCo's) instead of
    the robot's own estimate (the last footfall): what the blind landing costs. The observation is unchanged."""

    def __post_init__(self) -> None:
        check_range(self, CONTROLLER_BOUNDS)
        require(self.apex_law in APEX_LAWS, f"apex_law must be one of {list(APEX_LAWS)}, got {self.apex_law!r}")
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            if f.name in ("ground_preview", "apex_law"):
                continue
            if f.name in (
                "thrust_height_gain",
                "thrust_pull_max_fraction",
                "retraction_speed_ratio",
                "retraction_offset_max_rad",
                "landing_speed_ratio",
                "landing_late_speed_ratio",
                "landing_release_height_m",
                "retraction_late_speed_ratio",
                "traction_margin_rad",
                "ground_estimate_deadband_m",
            ):
                require(value >= 0, f"{f.name} must be >= 0, got {value}")
            else:
                require(value > 0, f"{f.name} must be > 0, got {value}")
