"""Section ``env`` of ``configs/hopper.yaml``: the env's action bounds, targets, reward, terminations and
rendering, :class:`EnvConfig`."""

from __future__ import annotations

import math

from slip_common.config import Bounds, check_range, require
from slip_model.params import Integer, Real, parameters

#: The physical range of each numeric :class:`EnvConfig` key, as :data:`~slip_env.config.hopper.HOPPER_BOUNDS`.
ENV_BOUNDS: Bounds = {
    "stiffness_min_n_per_m": (1.0, 1e7, False),
    "stiffness_max_n_per_m": (1.0, 1e7, False),
    "touchdown_angle_min_rad": (0.0, math.pi / 2, False),
    "touchdown_angle_max_rad": (0.0, math.pi / 2, False),
    "apex_height_target_m": (0.0, 10.0, True),
    "apex_descent_ratio": (0.0, 1.0, False),
    "target_speed_min_m_per_s": (0.0, 30.0, False),  # = slip_env.profiles.MAX_SPEED_M_PER_S
    "target_speed_max_m_per_s": (0.0, 30.0, False),
    "initial_speed_noise_m_per_s": (0.0, 30.0, False),
    "initial_height_noise_m": (0.0, 1.0, False),
    "max_hops": (1, 10_000_000, False),
    "reward_speed_weight": (0.0, 1e6, False),
    "reward_speed_scale_m_per_s": (0.0, 1e6, True),
    "reward_sweep_weight": (0.0, 1e6, False),
    "reward_height_weight": (0.0, 1e6, False),
    "reward_height_scale_m": (0.0, 1e6, True),
    "reward_alive_weight": (0.0, 1e6, False),
    "energy_cost_weight": (0.0, 1e6, False),
    "termination_penalty": (0.0, 1e6, False),
    "fall_height_m": (0.0, 10.0, True),
    "fall_pitch_rad": (0.0, math.pi, True),
    "foot_slip_max_m": (0.0, 100.0, True),
    "apex_time_cap_s": (0.1, 5.0, False),  # bounds the simulated time, hence the wall time, of one hop
    "render_fps": (1, 1000, False),
    "render_width": (16, 1280, False),  # the model's offscreen buffer is 1280 x 960
    "render_height": (16, 960, False),
}


@parameters
class EnvConfig:
    """Settings of ``SlipHopper-v0``: action bounds, targets, reward, termination, rendering.

    The reward weights and the sweep-use reference (``theta_max`` from
    :class:`slip_model.params.StrategyConfig`) are described term by term in
    :class:`slip_env.hopper.SlipHopperEnv`.

    The apex height target rises with the target speed where a landing from ``apex_height_target_m`` would
    come down flatter than ``apex_descent_ratio`` (vertical over forward speed at touchdown; 0 = a fixed
    target): :func:`slip_env.apex_target.apex_height_target_m`, the target of the controller, the reward and
    the starting state alike.
    """

    stiffness_min_n_per_m: Real = 1e3
    """The action's least leg stiffness (N/m) ..."""
    stiffness_max_n_per_m: Real = 1e5
    """... and its greatest (N/m)."""
    touchdown_angle_min_rad: Real = 0.0
    """The action's least touchdown angle, behind the vertical (rad) ..."""
    touchdown_angle_max_rad: Real = 0.7
    """... and its greatest (rad)."""
    apex_height_target_m: Real = 0.7
    """The least apex height target (m): the thrust law holds, the height reward measures from and the start
    takes ``max(apex_height_target_m, L0 + (apex_descent_ratio v)^2 / (2 g))`` at the target speed ``v``."""
    apex_descent_ratio: Real = 0.3
    """The apex target rises with speed so that a landing comes down at least this steep, vertical over forward
    speed at touchdown (0: a fixed target; :func:`slip_env.apex_target.apex_height_target_m`)."""
    target_speed_min_m_per_s: Real = 0.5
    """Without a reset option, the episode's constant target is uniform from this (m/s) ..."""
    target_speed_max_m_per_s: Real = 8.0
    """... to this (m/s)."""
    initial_speed_noise_m_per_s: Real = 0.3
    """The initial speed is the first target plus uniform noise of +- this (m/s; 0 = exact) ..."""
    initial_height_noise_m: Real = 0.01
    """... and the start's height ``apex_height_target_m`` +- this (m)."""
    max_hops: Integer = 1000
    """An episode is truncated after this many hops."""
    reward_speed_weight: Real = 1.0
    """The speed-tracking term's weight ..."""
    reward_speed_scale_m_per_s: Real = 0.5
    """... and the speed error it is measured in (m/s)."""
    reward_sweep_weight: Real = 0.5
    """The sweep-use term's weight."""
    reward_height_weight: Real = 0.2
    """The apex-height term's weight ..."""
    reward_height_scale_m: Real = 0.05
    """... and the height error it is measured in (m)."""
    reward_alive_weight: Real = 0.1
    """The reward of a hop that did not end the episode."""
    energy_cost_weight: Real = 0.0
    """The energy term's weight, on the hop's positive actuator work over ``m g L0`` (0 = off)."""
    termination_penalty: Real = 10.0
    """Minus the reward of a hop that ended the episode."""
    fall_height_m: Real = 0.3
    """A hop ends the episode with the hip below this height above its floor (m) ..."""
    fall_pitch_rad: Real = 0.8
    """... with ``|body pitch|`` above this (rad) ..."""
    foot_slip_max_m: Real = 0.05
    """... with the foot sliding farther than this in a stance (m) ..."""
    apex_time_cap_s: Real = 2.0
    """... or with no apex within this of the last one (s)."""
    render_fps: Integer = 30
    """Frames per second of simulated time (``rgb_array_list``, ``human``)."""
    render_width: Integer = 480
    """A frame's width (pixels) ..."""
    render_height: Integer = 360
    """... and height (pixels)."""

    def __post_init__(self) -> None:
        check_range(self, ENV_BOUNDS)
        require(
            0 < self.stiffness_min_n_per_m < self.stiffness_max_n_per_m,
            "need 0 < stiffness_min_n_per_m < stiffness_max_n_per_m",
        )
        require(
            0 <= self.touchdown_angle_min_rad < self.touchdown_angle_max_rad < math.pi / 2,
            "need 0 <= touchdown_angle_min_rad < touchdown_angle_max_rad < pi/2",
        )
        require(
            0 <= self.target_speed_min_m_per_s <= self.target_speed_max_m_per_s,
            "need 0 <= target_speed_min_m_per_s <= target_speed_max_m_per_s",
        )
        require(self.apex_height_target_m > 0, "apex_height_target_m must be > 0")
        require(self.max_hops >= 1, f"max_hops must be >= 1, got {self.max_hops}")
        for name in (
            "reward_speed_scale_m_per_s",
            "reward_height_scale_m",
            "fall_height_m",
            "fall_pitch_rad",
            "foot_slip_max_m",
            "apex_time_cap_s",
            "render_fps",
            "render_width",
            "render_height",
        ):
            require(getattr(self, name) > 0, f"{name} must be > 0, got {getattr(self, name)}")
        for name in (
            "initial_speed_noise_m_per_s",
            "initial_height_noise_m",
            "reward_speed_weight",
            "reward_sweep_weight",
            "reward_height_weight",
            "reward_alive_weight",
            "energy_cost_weight",
            "termination_penalty",
        ):
            require(getattr(self, name) >= 0, f"{name} must be >= 0, got {getattr(self, name)}")
