"""An episode of ``SlipHopper-v0`` as Python holds it: the reset's request, the start it draws, the state that
the coming hops depend on besides the simulator (one dataclass, :class:`EpisodeState`), and the env's snapshot.

A snapshot (:class:`EnvSnapshot`) is a copy of the episode state, of the simulator's state
(:class:`slip_env.simulation.SimulatorSnapshot`), of the reset generator and of the renderer's frame clock and
slabs: a field added to :class:`EpisodeState` is in every snapshot with nothing else to write.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from slip_env import validation
from slip_env.apex_target import apex_height_target_m
from slip_env.disturbances import DisturbanceDraws
from slip_env.hop_record import HopMeasurement
from slip_env.profiles import ConstantProfile, SpeedProfile, checked_profile
from slip_env.simulation import SimulatorSnapshot
from slip_model import observation as obs_layout
from slip_model.strategy import start_pose

#: The keys ``reset(options=...)`` takes (the env docstring's Starting State).
RESET_OPTIONS = ("target_speed", "speed_profile", "initial_speed", "ground_heights_m")


@dataclasses.dataclass(frozen=True)
class ResetRequest:
    """A reset's seed and options, each checked (:mod:`slip_env.validation`): ``profile`` None = a random
    constant target (else ``first_target_m_per_s`` is its first), ``initial_speed_m_per_s`` None = the target
    plus noise, ``scripted_ground`` None = the nominal floor."""

    seed: int | None = None
    profile: SpeedProfile | None = None
    first_target_m_per_s: float | None = None
    initial_speed_m_per_s: float | None = None
    scripted_ground: tuple[float, ...] | None = None

    @classmethod
    def of(cls, seed: Any, options: Any) -> ResetRequest:
        """The request of ``reset(seed=seed, options=options)``; every option fails by name
        (:class:`~slip_env.validation.InvalidInputError`), before anything changes."""
        if seed is not None:
            seed = validation.integer(seed, "seed", 0)
        if options is not None and not isinstance(options, Mapping):
            raise validation.InvalidInputError("options", f"must be a dict or None, got {type(options).__name__}")
        options = dict(options or {})
        unknown = sorted(str(k) for k in set(options) - set(RESET_OPTIONS))
        if unknown:
            raise validation.InvalidInputError("options", f"has unknown key(s) {unknown}; known: {list(RESET_OPTIONS)}")
        if "speed_profile" in options and "target_speed" in options:
            raise validation.InvalidInputError("options", "may give target_speed or speed_profile, not both")
        profile = None
        if "speed_profile" in options:
            profile = checked_profile(options["speed_profile"])
        elif "target_speed" in options:
            profile = ConstantProfile(validation.speed(options["target_speed"], "reset option target_speed"))
        initial_speed = None
        if "initial_speed" in options:
            initial_speed = validation.speed(options["initial_speed"], "reset option initial_speed")
        ground = None
        if "ground_heights_m" in options:
            ground = validation.ground_heights(options["ground_heights_m"], "reset option ground_heights_m")
        # A custom profile's first target is asked for here, so that a bad one fails before the reset changes anything.
        first_target = None if profile is None else profile.target_speed(0)
        return cls(seed, profile, first_target, initial_speed, ground)


@dataclasses.dataclass(frozen=True)
class EpisodeStart:
    """Where an episode starts: a flight apex at ``height_m``, moving at ``initial_speed_m_per_s``, the leg aimed
    at ``leg_angle_rad`` (absolute, ahead of the vertical) with the spring ``stiffness_n_per_m``."""

    profile: SpeedProfile
    target_speed_m_per_s: float
    initial_speed_m_per_s: float
    height_m: float
    leg_angle_rad: float
    stiffness_n_per_m: float

    @classmethod
    def draw(cls, rng: np.random.Generator, config: Any, request: ResetRequest) -> EpisodeStart:
        """The start of ``request`` for a :class:`~slip_env.config.SlipHopperConfig`, its random parts from the
        reset generator ``rng``: the target (without a profile), the initial speed's and the height's noise.

        As in Gymnasium's MuJoCo envs the start is perturbed from the seed whatever the options, so that
        seeds of an evaluation are distinct runs; the noise scales are config keys (0 = exact).
        """
        cfg, hopper = config.env, config.hopper
        profile, target = request.profile, request.first_target_m_per_s
        if profile is None:
            target = float(rng.uniform(cfg.target_speed_min_m_per_s, cfg.target_speed_max_m_per_s))
            profile = ConstantProfile(target)
        initial_speed = request.initial_speed_m_per_s
        if initial_speed is None:
            noise = cfg.initial_speed_noise_m_per_s
            initial_speed = max(target + float(rng.uniform(-noise, noise)), 0.0)
        height = apex_height_target_m(cfg, hopper, target)
        height += float(rng.uniform(-cfg.initial_height_noise_m, cfg.initial_height_noise_m))
        leg_angle, stiffness = start_pose(initial_speed, hopper.mass_kg, hopper.leg_rest_length_m, config.strategy)
        stiffness = float(np.clip(stiffness, cfg.stiffness_min_n_per_m, cfg.stiffness_max_n_per_m))
        return cls(profile, target, initial_speed, height, leg_angle, stiffness)


@dataclasses.dataclass
class EpisodeState:
    """What the coming hops depend on besides the simulator, in one place (a snapshot copies it whole).

    Attributes:
        profile: the episode's speed profile.
        hop: the index of the hop about to be made.
        last: the last hop that did not end the episode (its stance time and angles are observed).
        observation: the apex observation the policy sees (float32).
        exact_observation: the exact one (what the thrust law uses; the same unless ``observation_noise_std``).
        expected_hop_s: the coming hop's expected duration (a push's moment is uniform over it): the last hop's.
        scripted_ground: the floor heights (m) under landings 1, 2, ... (``reset`` option ``ground_heights_m``;
            the last one holds after the sequence ends), None = the nominal floor.
        draws: the disturbances' own generator and draws (None while every disturbance is off).
    """

    profile: SpeedProfile
    hop: int = 0
    last: HopMeasurement = dataclasses.field(default_factory=HopMeasurement)
    observation: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros(obs_layout.OBSERVATION_SIZE,
                                                                                 dtype=np.float32))
    exact_observation: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros(obs_layout.OBSERVATION_SIZE,
                                                                                       dtype=np.float32))
    expected_hop_s: float = 0.0
    scripted_ground: tuple[float, ...] | None = None
    draws: DisturbanceDraws | None = None

    @classmethod
    def begin(cls, start: EpisodeStart, config: Any, scripted_ground: tuple[float, ...] | None,
              draws: DisturbanceDraws | None) -> EpisodeState:
        """The state at the start's apex, as after the ascent of a hop of the strategy's stance time at the start
        angle; its first hop's expected duration the ballistic flight from this apex to a touchdown at the start
        angle and back, plus that stance (``config`` a :class:`~slip_env.config.SlipHopperConfig`)."""
        hopper, stance_s = config.hopper, config.strategy.stance_time_specified_s
        drop = max(start.height_m - hopper.leg_rest_length_m * math.cos(start.leg_angle_rad), 0.0)
        vy = obs_layout.touchdown_vertical_speed(
            start.height_m, start.leg_angle_rad, hopper.leg_rest_length_m, hopper.gravity_m_per_s2
        )
        last = HopMeasurement(stance_time=stance_s, touchdown_angle=start.leg_angle_rad,
                              liftoff_angle=start.leg_angle_rad, touchdown_vertical_speed=vy)
        expected_hop_s = 2.0 * math.sqrt(2.0 * drop / hopper.gravity_m_per_s2) + stance_s
        return cls(start.profile, 0, last, expected_hop_s=expected_hop_s, scripted_ground=scripted_ground,
                   draws=draws)

    def finish_hop(self, hop: HopMeasurement, duration_s: float) -> None:
        """Book a hop just made (of ``duration_s`` simulated seconds): the next one is expected to last as long."""
        self.expected_hop_s = duration_s
        self.hop += 1
        if hop.termination is None:
            self.last = hop

    def truncated(self, max_hops: int) -> bool:
        """Whether the episode is over by its length: ``max_hops`` hops made, or the end of a finite profile."""
        num_hops = self.profile.num_hops
        return self.hop >= max_hops or (num_hops is not None and self.hop >= num_hops)


@dataclasses.dataclass(frozen=True)
class EnvSnapshot:
    """An opaque, picklable copy of everything the next hops of a :class:`~slip_env.hopper.SlipHopperEnv` depend
    on (its ``get_state()``); restore it with its ``set_state()``.

    Fields are private to the env and may change between versions; ``config`` and ``normalize_actions``
    identify the env it came from (a snapshot fits envs built with the same ones).
    """

    config: Any
    normalize_actions: bool
    sim: SimulatorSnapshot
    episode: EpisodeState
    #: Gymnasium's reset generator and its seed (``np_random``, ``np_random_seed``).
    reset_generator: tuple[Any, Any]
    #: The renderer's frame clock and landing slabs (:meth:`slip_env.rendering.HopRenderer.get_state`).
    scene: Any
