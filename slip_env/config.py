"""Configuration of ``SlipHopper-v0``: the physical hopper, its low-level controller and the env.

Three frozen parameter dataclasses, one per YAML section of ``configs/hopper.yaml`` (their Python
defaults are the one source of defaults; the file overrides them), and :class:`SlipHopperConfig`,
which adds the paper's touchdown ``strategy`` (read from ``configs/paper.yaml``, its one place):

* :class:`HopperConfig` (``hopper``): the MuJoCo model (masses, lengths, joints, contact, timestep);
* :class:`ControllerConfig` (``controller``): gains and limits of the in-hop three-part controller;
* :class:`EnvConfig` (``env``): action bounds, reward weights, termination thresholds, targets.

SI units throughout; the one exception is ``hip_damping_n_m_s_per_deg`` (the paper's unit), whose
SI value is the property :attr:`HopperConfig.hip_damping_n_m_s_per_rad`.

Every numeric key has a physical range (:data:`HOPPER_BOUNDS`, :data:`CONTROLLER_BOUNDS`,
:data:`ENV_BOUNDS`); a value outside it, from YAML or as an env keyword, raises
:class:`slip_common.config.ConfigError` naming the key and the range.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from slip_common.config import (
    CONFIG_DIR,
    Bounds,
    apply_overrides,
    check_range,
    check_sections,
    from_mapping,
    load_section,
    load_yaml,
    require,
)
from slip_env.disturbances import DisturbanceConfig
from slip_model.params import Flag, Integer, Real, StrategyConfig, Text, parameters

#: The env's default YAML file (present in a source checkout): overrides of the Python defaults.
DEFAULT_CONFIG_PATH = CONFIG_DIR / "hopper.yaml"

INTEGRATORS = ("Euler", "implicitfast", "implicit", "RK4")
#: Largest ``apex_time_cap_s / timestep_s``: a hop that never reaches its apex stops within this many steps.
MAX_STEPS_PER_HOP = 50_000
FRICTION_CONES = ("elliptic", "pyramidal")

# Why bounds: every env keyword must fail by name on a nonsense value (a 1 ns timestep never finishes a hop,
# a 1 ug body only gives a MuJoCo compiler message), not inside MuJoCo.
#: The physical range of each numeric :class:`HopperConfig` key, ``(low, high, low_is_open)``
#: (:data:`slip_common.config.Bounds`); units are those of the key's name.
HOPPER_BOUNDS: Bounds = {
    "mass_kg": (1.0, 500.0, False),
    "body_pitch_inertia_kg_m2": (1e-3, 1e3, False),
    "body_to_leg_mass_ratio": (1.0, 1e3, False),
    "leg_rest_length_m": (0.1, 3.0, False),
    "thigh_length_m": (0.05, 3.0, False),  # a rod under 2.5 cm has inertias MuJoCo's compiler rejects
    "foot_radius_m": (1e-3, 0.1, False),
    "gravity_m_per_s2": (0.1, 100.0, False),
    "friction_coefficient": (0.01, 10.0, False),
    "leg_damping_n_s_per_m": (0.0, 1e4, False),
    "hip_damping_n_m_s_per_deg": (0.0, 10.0, False),
    "leg_compression_max_m": (1e-3, 3.0, False),
    "leg_extension_max_m": (1e-3, 1.0, False),
    "timestep_s": (2e-5, 1e-3, False),  # <= 2.5e5 MuJoCo steps per hop at the longest apex_time_cap_s
    "flight_timestep_s": (2e-5, 2e-3, False),
    "contact_timeconst_s": (4e-5, 0.1, False),
    "contact_dampratio": (0.01, 10.0, False),
    "contact_impedance_min": (0.0001, 0.95, False),
    "contact_impedance_width_m": (1e-6, 0.01, False),
    "friction_impratio": (0.1, 100.0, False),
}

#: The stance laws of the apex height (``ControllerConfig.apex_law``): ``"energy"``, the whole-body energy
#: balance of the push; ``"predicted"``, the push (or hold-back) whose predicted liftoff gives the target apex.
APEX_LAWS: tuple[str, ...] = ("energy", "predicted")

#: The physical range of each numeric :class:`ControllerConfig` key, as :data:`HOPPER_BOUNDS`.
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

#: The physical range of each numeric :class:`EnvConfig` key, as :data:`HOPPER_BOUNDS`.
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
class HopperConfig:
    """The planar one-legged hopper of the paper's co-simulation (spec section 5).

    A body (``mass_kg``, pitch inertia) slides in x and z and pitches; a thigh hangs on a hip hinge
    at the body's centre of mass, so leg forces through the hip exert no pitch torque; a shank
    slides on a prismatic joint along the thigh, its spring being MuJoCo's joint spring (stiffness
    written per hop, ``springref`` at rest length). The leg mass ``mass_kg / body_to_leg_mass_ratio``
    is split evenly between thigh and shank. ``leg_rest_length_m`` is hip to foot contact point.

    MuJoCo has one sliding friction coefficient; ``friction_coefficient`` defaults to the paper's
    *dynamic* 0.75 (not the static 0.8): the foot of a soft-contact simulator always creeps a little,
    so the kinetic value is the one that bounds the force ratio it can sustain, and the lower value
    is the conservative one (tan 30 deg = 0.58 still fits inside it).

    Numerics (checked by ``tests/test_env_physics.py`` against the exact SLIP stance over 1-15 m/s and
    10-35 deg): semi-implicit Euler at ``timestep_s`` = 50 us in stance and near every event, at
    ``flight_timestep_s`` = 0.5 ms far from them; contacts at MuJoCo's stiffest time constant for the
    stance step (2 x 50 us), a little overdamped (1.5), with an impedance (MuJoCo's solimp) of
    ``contact_impedance_min`` = 0.5 over the first ``contact_impedance_width_m`` = 60 um of penetration
    rising to 0.95 beyond: a lightly loaded foot (just after touchdown, just before liftoff) then
    settles a few microns into the floor instead of losing it for single steps, while a loaded one
    meets the stiff contact; the elliptic friction cone (a pyramidal one couples normal and friction forces at its
    edges and chatters more); a 3 mm foot, whose rolling moves the SLIP pivot by at most a few
    millimetres per stance; ``friction_impratio`` 10 makes the friction constraint ten times harder
    than the normal one, so the foot does not creep under high tangential force.
    """

    mass_kg: Real = 30.0
    body_pitch_inertia_kg_m2: Real = 2.5
    body_to_leg_mass_ratio: Real = 20.0
    leg_rest_length_m: Real = 0.6
    thigh_length_m: Real = 0.3
    foot_radius_m: Real = 0.003
    gravity_m_per_s2: Real = 9.81
    friction_coefficient: Real = 0.75
    leg_damping_n_s_per_m: Real = 10.0
    hip_damping_n_m_s_per_deg: Real = 1e-6
    leg_compression_max_m: Real = 0.25
    leg_extension_max_m: Real = 0.05
    timestep_s: Real = 5e-5
    flight_timestep_s: Real = 5e-4
    integrator: Text = "Euler"
    contact_timeconst_s: Real = 1e-4
    contact_dampratio: Real = 1.5
    contact_impedance_min: Real = 0.5
    contact_impedance_width_m: Real = 6e-5
    friction_impratio: Real = 10.0
    friction_cone: Text = "elliptic"

    def __post_init__(self) -> None:
        check_range(self, HOPPER_BOUNDS)
        for name in (
            "friction_impratio",
            "mass_kg",
            "body_pitch_inertia_kg_m2",
            "body_to_leg_mass_ratio",
            "leg_rest_length_m",
            "thigh_length_m",
            "foot_radius_m",
            "gravity_m_per_s2",
            "friction_coefficient",
            "leg_compression_max_m",
            "leg_extension_max_m",
            "timestep_s",
            "flight_timestep_s",
            "contact_timeconst_s",
            "contact_dampratio",
        ):
            require(getattr(self, name) > 0, f"{name} must be > 0, got {getattr(self, name)}")
        for name in ("leg_damping_n_s_per_m", "hip_damping_n_m_s_per_deg"):
            require(getattr(self, name) >= 0, f"{name} must be >= 0, got {getattr(self, name)}")
        require(
            self.foot_radius_m < self.thigh_length_m < self.leg_rest_length_m - self.foot_radius_m,
            "need foot_radius_m < thigh_length_m < leg_rest_length_m - foot_radius_m",
        )
        require(
            self.leg_rest_length_m - self.thigh_length_m >= 0.05,
            "the shank (leg_rest_length_m - thigh_length_m) must be >= 0.05 m",
        )
        require(
            self.leg_compression_max_m < self.leg_rest_length_m - self.thigh_length_m,
            "leg_compression_max_m must be shorter than the shank (leg_rest_length_m - thigh_length_m)",
        )
        require(
            self.flight_timestep_s >= self.timestep_s,
            "flight_timestep_s must be >= timestep_s (the stance step)",
        )
        require(self.integrator in INTEGRATORS, f"integrator must be one of {INTEGRATORS}, got {self.integrator!r}")
        require(
            self.friction_cone in FRICTION_CONES,
            f"friction_cone must be one of {FRICTION_CONES}, got {self.friction_cone!r}",
        )
        require(
            self.contact_timeconst_s >= 2 * self.timestep_s,
            "contact_timeconst_s must be >= 2 * timestep_s (MuJoCo's stability rule for soft contacts)",
        )

    @property
    def leg_mass_kg(self) -> float:
        """Thigh plus shank mass, kg."""
        return self.mass_kg / self.body_to_leg_mass_ratio

    @property
    def segment_mass_kg(self) -> float:
        """Mass of the thigh and of the shank (each half the leg), kg."""
        return 0.5 * self.leg_mass_kg

    @property
    def hip_damping_n_m_s_per_rad(self) -> float:
        """The hip damping in SI: N m s/deg * (180/pi) deg/rad."""
        return self.hip_damping_n_m_s_per_deg * 180.0 / math.pi

    @property
    def sprung_mass_kg(self) -> float:
        """Body plus thigh, kg: what the leg spring carries in stance (the shank stops at touchdown).

        The SLIP point mass an analytic policy plans for (:attr:`slip_env.hopper.SlipHopperEnv.robot`).
        """
        return self.mass_kg + self.segment_mass_kg


@parameters
class ControllerConfig:
    """Gains of the in-hop three-part controller (see :mod:`slip_env.controller`).

    Hip gains act on the absolute leg angle (body pitch + hip angle) in flight and on body pitch in
    stance; the leg servo acts on the prismatic joint in flight only.

    ``ground_preview`` (default False) is privileged, for reference measurements only: the controller
    plans each landing on the true floor of that landing (MuJoCo's), where a robot plans on its own
    floor estimate (the last footfall). It measures what the blind landing costs: the same robot,
    stiffness models and policy, sighted. The policy's observation is unchanged.

    ``apex_law`` (one of :data:`APEX_LAWS`, default ``"predicted"``) selects the rebound's law of the apex
    height: ``"energy"`` balances the whole robot's mechanical energy; ``"predicted"`` solves for the push,
    or hold-back of at most ``thrust_pull_max_fraction`` of the spring's force, whose predicted liftoff
    reaches the target apex over the floor of this landing (docs/design.md, "The apex").
    """

    control_period_s: Real = 1e-3
    swing_kp_n_m_per_rad: Real = 300.0
    swing_kd_n_m_s_per_rad: Real = 20.0
    swing_torque_max_n_m: Real = 250.0
    retraction_speed_ratio: Real = 1.0
    retraction_offset_max_rad: Real = 0.45
    retraction_time_s: Real = 0.06
    pitch_kp_n_m_per_rad: Real = 300.0
    pitch_kd_n_m_s_per_rad: Real = 100.0
    pitch_torque_max_n_m: Real = 200.0
    leg_servo_kp_n_per_m: Real = 2e5
    leg_servo_damping_ratio: Real = 1.0
    leg_retraction_m: Real = 0.1
    leg_extension_lead_s: Real = 0.06
    landing_window_s: Real = 0.03
    landing_late_speed_ratio: Real = 0.9
    landing_release_height_m: Real = 1e-4
    landing_speed_ratio: Real = 1.0
    retraction_late_speed_ratio: Real = 0.0
    traction_margin_rad: Real = 0.2
    ground_estimate_deadband_m: Real = 3e-3
    thrust_height_gain: Real = 1.0
    thrust_max_n: Real = 6000.0
    apex_law: Text = "predicted"
    thrust_pull_max_fraction: Real = 0.5
    ground_preview: Flag = False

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
    stiffness_max_n_per_m: Real = 1e5
    touchdown_angle_min_rad: Real = 0.0
    touchdown_angle_max_rad: Real = 0.7
    apex_height_target_m: Real = 0.7
    apex_descent_ratio: Real = 0.3
    target_speed_min_m_per_s: Real = 0.5
    target_speed_max_m_per_s: Real = 8.0
    initial_speed_noise_m_per_s: Real = 0.3
    initial_height_noise_m: Real = 0.01
    max_hops: Integer = 1000
    reward_speed_weight: Real = 1.0
    reward_speed_scale_m_per_s: Real = 0.5
    reward_sweep_weight: Real = 0.5
    reward_height_weight: Real = 0.2
    reward_height_scale_m: Real = 0.05
    reward_alive_weight: Real = 0.1
    energy_cost_weight: Real = 0.0
    termination_penalty: Real = 10.0
    fall_height_m: Real = 0.3
    fall_pitch_rad: Real = 0.8
    foot_slip_max_m: Real = 0.05
    apex_time_cap_s: Real = 2.0
    render_fps: Integer = 30
    render_width: Integer = 480
    render_height: Integer = 360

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


@parameters
class SlipHopperConfig:
    """Everything :class:`slip_env.hopper.SlipHopperEnv` is built from: the three sections of
    ``configs/hopper.yaml`` and the paper's touchdown ``strategy`` (from ``configs/paper.yaml``)."""

    hopper: HopperConfig = dataclasses.field(default_factory=HopperConfig)
    controller: ControllerConfig = dataclasses.field(default_factory=ControllerConfig)
    env: EnvConfig = dataclasses.field(default_factory=EnvConfig)
    disturbances: DisturbanceConfig = dataclasses.field(default_factory=DisturbanceConfig)
    strategy: StrategyConfig = dataclasses.field(default_factory=StrategyConfig)

    def __post_init__(self) -> None:
        # The stance is stepped (and read) one physics step at a time: bound a hop's step count, hence
        # its wall time, whatever the timestep and the apex time cap (no hop may hang a caller).
        steps = self.env.apex_time_cap_s / self.hopper.timestep_s
        require(
            steps <= MAX_STEPS_PER_HOP,
            f"apex_time_cap_s / timestep_s must be <= {MAX_STEPS_PER_HOP} physics steps per hop, got "
            f"{self.env.apex_time_cap_s:g} s / {self.hopper.timestep_s:g} s = {steps:.0f}",
        )


#: The sections of the env's YAML file (``configs/hopper.yaml``).
FILE_SECTIONS = ("hopper", "controller", "env", "disturbances")
#: The file the env's ``strategy`` section comes from: the paper's strategy has one place, ``configs/paper.yaml``.
STRATEGY_CONFIG_PATH = CONFIG_DIR / "paper.yaml"


def load_hopper_config(path: str | Path | None = None, overrides: Mapping[str, Any] | None = None) -> SlipHopperConfig:
    """The env's config: the Python defaults, then ``path``'s sections, the paper's strategy, then ``overrides``.

    Args:
        path: a YAML file with sections ``hopper``, ``controller``, ``env`` (default ``configs/hopper.yaml``
            where present). The ``strategy`` section is read from ``configs/paper.yaml`` (its one place).
        overrides: ``section.key`` keys (``env.max_hops``, the syntax of the command line), bare keys of
            exactly one section (``max_hops``), or a section name with a mapping (``strategy={...}``).

    Raises:
        ConfigError: an unknown section or key, or a bad value, naming the file (or ``SlipHopperEnv
            options``) and the dotted key.
    """
    if path is None:
        path = DEFAULT_CONFIG_PATH if DEFAULT_CONFIG_PATH.is_file() else None
    data: dict[str, Any] = {}
    if path is not None:
        check_sections(path, FILE_SECTIONS)
        data = load_yaml(path)
    if STRATEGY_CONFIG_PATH.is_file():
        strategy = load_section(StrategyConfig, STRATEGY_CONFIG_PATH, "strategy")
        data["strategy"] = {f.name: getattr(strategy, f.name) for f in dataclasses.fields(strategy)}
    config = from_mapping(SlipHopperConfig, data, str(path) if path is not None else "defaults")
    return apply_overrides(config, overrides, "SlipHopperEnv options")
