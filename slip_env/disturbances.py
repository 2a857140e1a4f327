"""The world is not the model: uneven ground, pushes, sensing noise and an inexact actuator, per hop.

:class:`DisturbanceConfig` is the ``disturbances`` section of ``configs/hopper.yaml`` (also ``gym.make``
keywords); every keyword is off (0) by default. :class:`DisturbanceDraws` draws one hop's disturbances
(:class:`HopDisturbance`) and the noise of one apex observation from its own generator, which the env
seeds from its ``reset(seed)`` generator only when a keyword is on: with every keyword off the env
draws from its reset generator alone, exactly what the golden hops were recorded with.

Why every hop draws every variate (whichever keywords are on), in one fixed order: a seed then meets
the same standard-normal ground, push and spring errors at every magnitude of a sweep (common random
numbers), so the fall-rate curves of a robustness sweep are not blurred by independent draws.

How each disturbance reaches MuJoCo is :class:`slip_env.hopper.SlipHopperEnv`'s and the hop loop's
business (:mod:`slip_env.hop_kernel`); this module only holds the settings and the draws.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from slip_common.config import Bounds, ConfigError, check_range
from slip_model import observation as obs_layout
from slip_model.params import Real, Text, parameters

#: Normal draws are clipped to this many standard deviations (a bounded disturbance: no 6-sigma cliff).
CLIP_SIGMAS = 3.0

#: ``(low, high, low_is_open)`` per keyword (the form of :data:`slip_env.config.env.ENV_BOUNDS`; checked by
#: :func:`slip_common.config.check_range`, since ``slip_env.config`` imports this module).
#: ``stiffness_error_std`` < 1/3: the realised spring, at most ``1 + 3 std`` and at least ``1 - 3 std``
#: times the command, stays a spring (positive stiffness).
DISTURBANCE_BOUNDS: Bounds = {
    "terrain_step_std_m": (0.0, 0.1, False),
    "push_impulse_n_s": (0.0, 1000.0, False),
    "push_probability": (0.0, 1.0, False),
    "observation_noise_std": (0.0, 1.0, False),
    "stiffness_error_std": (0.0, 0.33, False),
    "touchdown_angle_error_std_deg": (0.0, 10.0, False),
}

#: Named mixes of the disturbances (``field_preset``), the ground and the robot a runner meets at once:
#: ``field-mild`` (2 cm bumps, 3 % sensing noise, 10 % spring error, 1 deg aim error, 20 N s pushes on one
#: hop in five) and ``field-harsh`` (twice the bumps, the aim error and the pushes, more noise and spring
#: error). Why named: a runner meets several of them at once, and one keyword makes such a run the same in
#: every command (the env, the robustness job, a training config).
FIELD_PRESETS: dict[str, dict[str, float]] = {
    "field-mild": {
        "terrain_step_std_m": 0.02,
        "observation_noise_std": 0.03,
        "stiffness_error_std": 0.10,
        "touchdown_angle_error_std_deg": 1.0,
        "push_impulse_n_s": 20.0,
        "push_probability": 0.2,
    },
    "field-harsh": {
        "terrain_step_std_m": 0.04,
        "observation_noise_std": 0.05,
        "stiffness_error_std": 0.20,
        "touchdown_angle_error_std_deg": 2.0,
        "push_impulse_n_s": 40.0,
        "push_probability": 0.3,
    },
}
#: ``field_preset`` when no mix is selected.
NO_PRESET = "none"

#: The ground models of ``terrain_model``: a fresh height about the nominal floor under every landing
#: (``independent``), or a height that differs from the previous landing's by the draw (``random_walk``).
TERRAIN_MODELS: tuple[str, ...] = ("independent", "random_walk")

#: The apex observation's elements that are measured by the robot's sensors (they get the relative
#: noise of ``observation_noise_std``). Not measured: ``target_speed`` (a command) and
#: ``next_touchdown_vertical_speed``, which is computed from the (noisy) apex height and last touchdown
#: angle, as the robot would compute it.
MEASURED_OBSERVATION_ELEMENTS: tuple[int, ...] = (
    obs_layout.FORWARD_SPEED,
    obs_layout.APEX_HEIGHT,
    obs_layout.LAST_STANCE_TIME,
    obs_layout.LAST_TOUCHDOWN_ANGLE,
    obs_layout.LAST_LIFTOFF_ANGLE,
    obs_layout.BODY_PITCH,
    obs_layout.BODY_PITCH_RATE,
    obs_layout.LAST_TOUCHDOWN_VERTICAL_SPEED,
)


@parameters
class DisturbanceConfig:
    """Disturbances of ``SlipHopper-v0`` (section ``disturbances``); all off (0) by default. A normal draw
    ``z`` is clipped to +-:data:`CLIP_SIGMAS`.

    A negative, NaN or too large value, a probability outside [0, 1] or a non-number raises
    :class:`slip_common.config.ConfigError` (a ``ValueError``) naming the keyword.
    """

    terrain_step_std_m: Real = 0.0
    """The ground under each landing is at a random height, normal with this std (m); the policy does not see
    it (the apex height is measured from the ground the hopper stands on). ``info["ground_height_m"]``."""
    terrain_model: Text = "independent"
    """How those heights follow each other (one of :data:`TERRAIN_MODELS`): ``"independent"``, each about the
    nominal floor, fresh each hop (bumps); ``"random_walk"``, each the previous landing's plus the draw (rolling
    ground)."""
    push_impulse_n_s: Real = 0.0
    """A horizontal push on the body of this impulse (N s), random sign, at a moment uniform over the hop's
    expected duration ... ``info["push_impulse_n_s"]`` (signed, 0.0 when none was applied)."""
    push_probability: Real = 0.0
    """... with this probability per hop."""
    observation_noise_std: Real = 0.0
    """Relative noise on the measured apex observation (:data:`MEASURED_OBSERVATION_ELEMENTS`):
    ``value * (1 + std * z)``; the in-hop controller works with its own, exact, state."""
    stiffness_error_std: Real = 0.0
    """The spring realised in a hop is the command times ``1 + std * z``; ``info["stiffness"]`` stays the
    command, ``info["realised_stiffness"]`` is the spring."""
    touchdown_angle_error_std_deg: Real = 0.0
    """The leg is aimed at the commanded touchdown angle plus a normal offset of this std (deg);
    ``info["touchdown_angle_error_rad"]``."""
    field_preset: Text = NO_PRESET
    """One of :data:`FIELD_PRESETS` (or ``"none"``) sets the keys above to that mix; a key given a non-zero value
    of its own keeps it (``field_preset="field-mild", terrain_step_std_m=0.04``: the mild mix, rougher ground)."""

    def __post_init__(self) -> None:
        if self.field_preset != NO_PRESET:
            if self.field_preset not in FIELD_PRESETS:
                raise ConfigError(
                    f"field_preset must be one of {[NO_PRESET, *FIELD_PRESETS]}, got {self.field_preset!r}"
                )
            for name, value in FIELD_PRESETS[self.field_preset].items():
                if getattr(self, name) == 0.0:
                    # A frozen dataclass: the preset fills the keys left off, once, as the config is built.
                    object.__setattr__(self, name, value)
        check_range(self, DISTURBANCE_BOUNDS)
        if self.terrain_model not in TERRAIN_MODELS:
            raise ConfigError(f"terrain_model must be one of {list(TERRAIN_MODELS)}, got {self.terrain_model!r}")

    @property
    def pushes(self) -> bool:
        """Whether a hop may be pushed (both the impulse and the probability are positive)."""
        return self.push_impulse_n_s > 0.0 and self.push_probability > 0.0

    @property
    def any_on(self) -> bool:
        """Whether any disturbance is on (the env then draws from its own generator)."""
        return (
            self.terrain_step_std_m > 0.0
            or self.pushes
            or self.observation_noise_std > 0.0
            or self.stiffness_error_std > 0.0
            or self.touchdown_angle_error_std_deg > 0.0
        )

    @property
    def touchdown_angle_error_std_rad(self) -> float:
        return math.radians(self.touchdown_angle_error_std_deg)


@dataclasses.dataclass(frozen=True)
class HopDisturbance:
    """One hop's disturbances (SI). ``push_delay_s``: time after the apex of the push, inf = no push."""

    ground_height_m: float = 0.0
    push_impulse_n_s: float = 0.0
    push_delay_s: float = math.inf
    stiffness_factor: float = 1.0
    touchdown_angle_error_rad: float = 0.0


#: The undisturbed hop.
NO_DISTURBANCE = HopDisturbance()


def _clipped_normal(rng: np.random.Generator, size: int | None = None) -> np.ndarray | float:
    return np.clip(rng.standard_normal(size), -CLIP_SIGMAS, CLIP_SIGMAS)


class DisturbanceDraws:
    """The disturbance draws of one episode, from a generator of their own (see the module docstring)."""

    def __init__(self, config: DisturbanceConfig, rng: np.random.Generator) -> None:
        self.config = config
        self.rng = rng
        #: The random ground offset of the last landing (m): where a random walk goes on from.
        self.ground_offset_m = 0.0

    def hop(self, expected_hop_duration_s: float) -> HopDisturbance:
        """The next hop's disturbances; the push moment is uniform over ``expected_hop_duration_s``."""
        cfg, rng = self.config, self.rng
        ground_z = float(_clipped_normal(rng))
        push_u, push_sign_u, push_moment_u = (float(x) for x in rng.random(3))
        stiffness_z = float(_clipped_normal(rng))
        angle_z = float(_clipped_normal(rng))
        pushed = cfg.pushes and push_u < cfg.push_probability
        step_m = cfg.terrain_step_std_m * ground_z
        self.ground_offset_m = step_m + (self.ground_offset_m if cfg.terrain_model == "random_walk" else 0.0)
        return HopDisturbance(
            ground_height_m=self.ground_offset_m,
            push_impulse_n_s=(cfg.push_impulse_n_s * (1.0 if push_sign_u < 0.5 else -1.0)) if pushed else 0.0,
            push_delay_s=push_moment_u * expected_hop_duration_s if pushed else math.inf,
            stiffness_factor=1.0 + cfg.stiffness_error_std * stiffness_z,
            touchdown_angle_error_rad=cfg.touchdown_angle_error_std_rad * angle_z,
        )

    def noisy_observation(self, values: np.ndarray, leg_rest_length_m: float, gravity_m_per_s2: float) -> np.ndarray:
        """``values`` (an apex observation, float64) with relative noise on the measured elements and the
        predicted touchdown speed recomputed from the noisy height and angle (a new array)."""
        z = _clipped_normal(self.rng, len(MEASURED_OBSERVATION_ELEMENTS))
        noisy = np.array(values, dtype=np.float64)
        std = self.config.observation_noise_std
        if std == 0.0:
            return noisy
        index = list(MEASURED_OBSERVATION_ELEMENTS)
        noisy[index] = noisy[index] * (1.0 + std * z)
        noisy[obs_layout.NEXT_TOUCHDOWN_VERTICAL_SPEED] = obs_layout.touchdown_vertical_speed(
            noisy[obs_layout.APEX_HEIGHT], noisy[obs_layout.LAST_TOUCHDOWN_ANGLE], leg_rest_length_m, gravity_m_per_s2
        )
        return noisy
