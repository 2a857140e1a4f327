"""Training under randomisation: per episode, a random world (ground, sensing, actuator errors, pushes, robot),
and a curriculum over its magnitude.

Two sections of a ``slip-bench train`` config: ``randomization`` (:class:`RandomizationConfig`, every key off
by default) and ``curriculum`` (:class:`CurriculumConfig`, off by default). :class:`WorldRandomizer` draws
one episode's world (:class:`EpisodeWorld`) from a generator of its own, seeded from the episode wrapper's
``reset(seed)`` (:class:`agents.training_envs.RandomTrainingEpisodes`), so the same seed gives the same
worlds. Why a generator of its own: the episode draws that existed before (speeds, the hidden mass and
friction) keep their stream, so a config without randomisation trains exactly as before.

What a world is made of, and how it reaches the hopper (only through ``SlipHopper-v0``'s own keywords, its
reset option ``ground_heights_m`` and its compiled model; the env is rebuilt when its keywords change):

* **The ground**, one family per episode, chosen uniformly among the families whose range is set (none with
  probability ``flat_ground_probability``): independent bumps (``terrain_step_std_m``: the env keyword with
  ``terrain_model: independent``), a random walk (``random_walk_std_m``: ``terrain_model: random_walk``), a
  curb (``curb_m``: one persistent step, up or down with equal chance, under a landing uniform over the
  episode) or stairs (``stairs_m``: :data:`slip_env.ground_shapes.STAIR_STEPS` steps up of that rise and down
  again, from a random landing); curbs and stairs are the scripted ground of :mod:`slip_env.ground_shapes`.
* **Sensing and actuation**: ``observation_noise_std``, ``stiffness_error_std``,
  ``touchdown_angle_error_std_deg`` and the pushes (``push_impulse_n_s`` with ``push_probability`` per
  hop), each the env keyword of that name (:class:`slip_env.disturbances.DisturbanceConfig`) at the drawn
  value.
* **The robot**: ``mass_scale`` and ``friction_scale`` multiply the compiled model's masses (and inertias)
  and friction, hidden from TMM and the learner (a payload and a floor the robot does not know);
  ``leg_length_scale`` rebuilds a geometrically similar hopper (leg, thigh and leg travel scaled), which
  TMM plans for, as it measures its own geometry.

Each range is ``[low, high]`` (drawn uniformly per episode) or ``[]`` (off). Every episode draws every
variate in one fixed order whichever keys are on (as :mod:`slip_env.disturbances` does), so switching one
key on does not reshuffle the others' draws.

The curriculum (``curriculum.enabled``) scales every drawn disturbance magnitude by a level ``s`` in [0, 1]
(``value = s x draw``; the robot factors ``1 + s x (draw - 1)``; the ground family and the curb's place are
drawn as without it). Rule: the level starts at ``initial_scale``; after each episode its length in hops
joins a window of the last ``window_episodes`` episodes, and when the window is full and its mean length
reaches ``promote_fraction`` of ``training.hops_per_episode`` the level rises by ``step`` (at most to 1)
and the window starts empty. Each training env keeps its own level (legged_gym's per-robot terrain levels);
it is counted in hops and episodes, never in wall time, so a run is the same on any machine, and it is
saved with the env's random state, so a resumed run continues at its level.
"""

from __future__ import annotations

import collections
import dataclasses
import math
from typing import Any

import numpy as np

from slip_common.config import require
from slip_env.disturbances import DISTURBANCE_BOUNDS
from slip_env.ground_shapes import MAX_SCRIPTED_HEIGHT_M, STAIR_STEPS, curb, staircase
from slip_model.params import Flag, Integer, Real, parameters

#: The ground families, in the order they are chosen from.
GROUND_FAMILIES: tuple[str, ...] = ("terrain_step_std_m", "random_walk_std_m", "curb_m", "stairs_m")
#: The keys that are env keywords of :class:`slip_env.disturbances.DisturbanceConfig` at the drawn value.
DISTURBANCE_KEYS: tuple[str, ...] = (
    "observation_noise_std", "stiffness_error_std", "touchdown_angle_error_std_deg", "push_impulse_n_s",
    "push_probability",
)
#: The robot's factors (1 = nominal).
ROBOT_KEYS: tuple[str, ...] = ("mass_scale", "friction_scale", "leg_length_scale")
#: Every range key, in the order of the draws.
RANGE_KEYS: tuple[str, ...] = (*GROUND_FAMILIES, *DISTURBANCE_KEYS, *ROBOT_KEYS)
#: The allowed ``[low, high]`` of each range key (units of its name; the robot's are factors of nominal).
RANGE_BOUNDS: dict[str, tuple[float, float]] = {
    "terrain_step_std_m": (0.0, DISTURBANCE_BOUNDS["terrain_step_std_m"][1]),
    "random_walk_std_m": (0.0, DISTURBANCE_BOUNDS["terrain_step_std_m"][1]),
    "curb_m": (0.0, MAX_SCRIPTED_HEIGHT_M),
    "stairs_m": (0.0, MAX_SCRIPTED_HEIGHT_M / STAIR_STEPS),
    **{key: (DISTURBANCE_BOUNDS[key][0], DISTURBANCE_BOUNDS[key][1]) for key in DISTURBANCE_KEYS},
    "mass_scale": (0.5, 2.0),
    "friction_scale": (0.2, 5.0),
    "leg_length_scale": (0.7, 1.3),
}
#: The lengths a randomised leg scales with it (a shorter leg with the nominal travel has no valid shank).
LEG_SCALED_LENGTHS: tuple[str, ...] = ("leg_rest_length_m", "thigh_length_m", "leg_compression_max_m")
#: The first landing a curb or a staircase may start under (the start's transient settles before it).
FIRST_STEP_LANDING = 3


@parameters
class RandomizationConfig:
    """Section ``randomization``: what each training episode draws (see the module docstring); all off.

    A range is ``[low, high]`` with ``low <= high`` inside :data:`RANGE_BOUNDS` (``[]``: off); a NaN, a
    wrong type or a range outside its bounds raises :class:`slip_common.config.ConfigError` naming the key.
    ``push_impulse_n_s`` and ``push_probability`` go together (one without the other pushes nothing).
    """

    terrain_step_std_m: tuple[Real, ...] = ()
    random_walk_std_m: tuple[Real, ...] = ()
    curb_m: tuple[Real, ...] = ()
    stairs_m: tuple[Real, ...] = ()
    flat_ground_probability: Real = 0.0
    observation_noise_std: tuple[Real, ...] = ()
    stiffness_error_std: tuple[Real, ...] = ()
    touchdown_angle_error_std_deg: tuple[Real, ...] = ()
    push_impulse_n_s: tuple[Real, ...] = ()
    push_probability: tuple[Real, ...] = ()
    mass_scale: tuple[Real, ...] = ()
    friction_scale: tuple[Real, ...] = ()
    leg_length_scale: tuple[Real, ...] = ()

    def __post_init__(self) -> None:
        for key in RANGE_KEYS:
            bounds = getattr(self, key)
            low, high = RANGE_BOUNDS[key]
            require(bounds == () or (len(bounds) == 2 and low <= bounds[0] <= bounds[1] <= high),
                    f"randomization.{key} must be [] (off) or [low, high] with {low:g} <= low <= high <= {high:g}, "
                    f"got {list(bounds)}")
        require(0.0 <= self.flat_ground_probability <= 1.0,
                f"randomization.flat_ground_probability must be in [0, 1], got {self.flat_ground_probability}")
        require(bool(self.push_impulse_n_s) == bool(self.push_probability),
                "randomization.push_impulse_n_s and push_probability go together: set both or neither")

    @property
    def ground_families(self) -> tuple[str, ...]:
        """The ground families whose range is set, in :data:`GROUND_FAMILIES` order."""
        return tuple(key for key in GROUND_FAMILIES if getattr(self, key))

    @property
    def enabled(self) -> bool:
        """Whether any key is on (then every training episode draws a world)."""
        return any(getattr(self, key) for key in RANGE_KEYS)

    def top(self, key: str) -> float | None:
        """The top of ``key``'s range (None: off): what a held-out test must reach or exceed."""
        bounds = getattr(self, key)
        return float(bounds[1]) if bounds else None


@parameters
class CurriculumConfig:
    """Section ``curriculum``: the magnitude level of the randomisation and its promotion rule (module docstring).

    ``initial_scale`` and ``step`` in (0, 1]; ``window_episodes`` >= 1; ``promote_fraction`` in (0, 1], of
    ``training.hops_per_episode``. Off (``enabled: false``), every draw is at full scale.
    """

    enabled: Flag = False
    initial_scale: Real = 0.25
    step: Real = 0.25
    window_episodes: Integer = 20
    promote_fraction: Real = 0.9

    def __post_init__(self) -> None:
        require(0.0 < self.initial_scale <= 1.0,
                f"curriculum.initial_scale must be in (0, 1], got {self.initial_scale}")
        require(0.0 < self.step <= 1.0, f"curriculum.step must be in (0, 1], got {self.step}")
        require(self.window_episodes >= 1, f"curriculum.window_episodes must be >= 1, got {self.window_episodes}")
        require(0.0 < self.promote_fraction <= 1.0,
                f"curriculum.promote_fraction must be in (0, 1], got {self.promote_fraction}")


@dataclasses.dataclass(frozen=True)
class EpisodeWorld:
    """One episode's world: ``env_overrides`` (``SlipHopperEnv`` keywords of the disturbances), the robot's
    factors, the scripted ground (``ground_heights_m``, None = none), the ground family (``"flat"`` = none)
    and the curriculum level it was drawn at."""

    env_overrides: dict[str, Any]
    mass_scale: float = 1.0
    friction_scale: float = 1.0
    leg_length_scale: float = 1.0
    ground_heights_m: tuple[float, ...] | None = None
    ground_family: str = "flat"
    scale: float = 1.0


#: A stream number mixed into the reset seed (``SeedSequence([seed, RANDOMIZATION_STREAM])``): the world's
#: generator is not the episode wrapper's own (seeded by ``seed`` alone).
RANDOMIZATION_STREAM = 41


class WorldRandomizer:
    """Draws the episodes' worlds of one training env and keeps its curriculum level (module docstring).

    ``hops_per_episode``: the training episode's length, where curbs and stairs are placed and what the
    curriculum's ``promote_fraction`` is a fraction of.
    """

    def __init__(self, config: RandomizationConfig, curriculum: CurriculumConfig, hops_per_episode: int) -> None:
        self.config = config
        self.curriculum = curriculum
        self.hops_per_episode = int(hops_per_episode)
        self.rng = np.random.default_rng()
        self.scale = curriculum.initial_scale if curriculum.enabled else 1.0
        self.window: collections.deque[int] = collections.deque(maxlen=curriculum.window_episodes)

    def seed(self, seed: int) -> None:
        """A new generator from ``seed`` (the episode wrapper's ``reset`` seed); the curriculum level is kept."""
        self.rng = np.random.default_rng([int(seed), RANDOMIZATION_STREAM])

    def draw(self) -> EpisodeWorld:
        """The next episode's world, at the present curriculum level."""
        cfg, rng, scale = self.config, self.rng, self.scale
        # Every variate, every episode, in one order: ground choice (flat, family, place, sign), then one
        # uniform per range key.
        flat_u, family_u, place_u, sign_u = (float(u) for u in rng.random(4))
        u = {key: float(rng.random()) for key in RANGE_KEYS}

        def value(key: str, neutral: float = 0.0) -> float | None:
            bounds = getattr(cfg, key)
            if not bounds:
                return None
            drawn = bounds[0] + u[key] * (bounds[1] - bounds[0])
            return neutral + scale * (drawn - neutral)

        overrides: dict[str, Any] = {}
        for key in DISTURBANCE_KEYS:
            drawn = value(key)
            if drawn is not None:
                overrides[key] = drawn
        families = cfg.ground_families
        family, ground = "flat", None
        if families and flat_u >= cfg.flat_ground_probability:
            family = families[min(int(family_u * len(families)), len(families) - 1)]
            magnitude = value(family)
            assert magnitude is not None
            if family in ("terrain_step_std_m", "random_walk_std_m"):
                overrides["terrain_step_std_m"] = magnitude
                overrides["terrain_model"] = "independent" if family == "terrain_step_std_m" else "random_walk"
            else:
                ground = self._scripted(family, magnitude, place_u, sign_u)
        factors = {key: value(key, 1.0) for key in ROBOT_KEYS}
        return EpisodeWorld(
            env_overrides=overrides,
            **{key: 1.0 if factor is None else factor for key, factor in factors.items()},
            ground_heights_m=ground,
            ground_family=family,
            scale=scale,
        )

    def _scripted(self, family: str, magnitude: float, place_u: float, sign_u: float) -> tuple[float, ...]:
        """A curb (up or down) or a staircase starting under a landing uniform over the episode."""
        length = STAIR_STEPS * 2 if family == "stairs_m" else 1
        last_start = max(self.hops_per_episode - length, FIRST_STEP_LANDING)
        step_hop = FIRST_STEP_LANDING + min(int(place_u * (last_start - FIRST_STEP_LANDING + 1)),
                                            last_start - FIRST_STEP_LANDING)
        if family == "curb_m":
            return curb(step_hop, magnitude if sign_u < 0.5 else -magnitude)
        return staircase(step_hop, magnitude)

    def episode_finished(self, hops: int) -> None:
        """Count a finished episode of ``hops`` hops; promote the level when the rule says so (module docstring)."""
        if not self.curriculum.enabled:
            return
        self.window.append(int(hops))
        full = len(self.window) == self.curriculum.window_episodes
        threshold = self.curriculum.promote_fraction * self.hops_per_episode
        if full and float(np.mean(self.window)) >= threshold and self.scale < 1.0:
            self.scale = min(1.0, self.scale + self.curriculum.step)
            self.window.clear()

    def state(self) -> dict[str, Any]:
        """The generator, the level and the window (JSON-serialisable), for checkpoints."""
        return {"rng": self.rng.bit_generator.state, "scale": self.scale, "window": list(self.window)}

    def set_state(self, state: dict[str, Any]) -> None:
        """Restore :meth:`state`."""
        rng = np.random.default_rng()
        rng.bit_generator.state = state["rng"]
        self.rng = rng
        self.scale = float(state["scale"])
        if not (0.0 <= self.scale <= 1.0 and math.isfinite(self.scale)):
            raise ValueError(f"randomization state: scale must be in [0, 1], got {self.scale!r}")
        self.window = collections.deque((int(h) for h in state["window"]), maxlen=self.curriculum.window_episodes)
