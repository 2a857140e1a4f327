"""The sections of ``configs/robustness.yaml``: what ``slip-bench robustness`` sweeps, strictly validated.

Three top-level sections: ``robustness`` (:class:`RobustnessConfig`: the grid and how to run it),
``policy`` (the analytic policies' gains, as in ``evaluation.yaml``) and ``env`` (``SlipHopperEnv``
keyword overrides for every cell: the nominal robot). Every bad key or value raises
:class:`slip_common.config.ConfigError` naming the file, the key and what is allowed, before any cell runs.
"""

from __future__ import annotations

import dataclasses
import itertools
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from baselines.policies import PolicyConfig, load_policy_config
from slip_common.config import (
    ConfigError,
    check_sections,
    load_section,
    load_yaml,
    replace_checked,
    require,
    split_overrides,
    unknown_keys_message,
)
from slip_env.config import load_hopper_config
from slip_env.disturbances import DISTURBANCE_BOUNDS
from slip_env.validation import MAX_SPEED_M_PER_S
from slip_model.params import Integer, Real, Text, parameters

#: The top-level sections a robustness YAML may hold.
SECTIONS = ("robustness", "policy", "env")
BACKENDS = ("local", "ray")
#: The disturbances a sweep may vary: each is the env keyword of its magnitude (slip_env/disturbances.py).
DISTURBANCES = (
    "terrain_step_std_m",
    "push_impulse_n_s",
    "observation_noise_std",
    "stiffness_error_std",
    "touchdown_angle_error_std_deg",
)
#: The grid's name of the undisturbed cells (magnitude 0 of every disturbance, run once).
UNDISTURBED = "none"
MAX_HOPS_PER_CELL = 10_000


@parameters
class Magnitudes:
    """Per disturbance (its env keyword), the swept magnitudes > 0, strictly increasing; () = not swept.

    Magnitude 0 is the undisturbed robot, run once per policy, speed and seed and shared by every curve.
    """

    terrain_step_std_m: tuple[Real, ...] = (0.01, 0.02, 0.04, 0.08)
    push_impulse_n_s: tuple[Real, ...] = (15.0, 30.0, 60.0)
    observation_noise_std: tuple[Real, ...] = (0.02, 0.05, 0.1)
    stiffness_error_std: tuple[Real, ...] = (0.1, 0.2, 0.3)
    touchdown_angle_error_std_deg: tuple[Real, ...] = ()

    def __post_init__(self) -> None:
        for name in DISTURBANCES:
            values = getattr(self, name)
            high = DISTURBANCE_BOUNDS[name][1]
            require(all(b > a for a, b in itertools.pairwise(values)),
                    f"magnitudes.{name} must be strictly increasing, got {list(values)}")
            bad = [v for v in values if not 0.0 < v <= high]
            require(not bad, f"magnitudes.{name} values must be in (0, {high:g}], got {bad} (0 is always run)")
        require(any(getattr(self, n) for n in DISTURBANCES), "magnitudes must sweep at least one disturbance")

    def swept(self) -> list[tuple[str, tuple[float, ...]]]:
        """``(disturbance, magnitudes)`` of every swept disturbance, in :data:`DISTURBANCES` order."""
        return [(name, tuple(getattr(self, name))) for name in DISTURBANCES if getattr(self, name)]


@parameters
class RobustnessConfig:
    """The grid of the robustness benchmark and how to run it (section ``robustness``).

    A *cell* is one policy at one constant target speed under one disturbance at one magnitude with one
    seed: ``hops`` hops from ``reset(seed)``, or fewer if it falls. ``push_probability``: the chance per
    hop of a push in the push cells. ``settle_hops``: hops left out of the settled speed RMSE.
    ``workers``: local processes, or CPUs of a Ray instance started here; ``ray_address``: a running
    Ray cluster instead (``backend: ray``).
    """

    policies: tuple[Text, ...] = ("tmm", "hmm", "numerical", "table", "ppo-residual")
    speeds_m_per_s: tuple[Real, ...] = (3.0, 6.0, 9.0, 12.0)
    magnitudes: Magnitudes = dataclasses.field(default_factory=Magnitudes)
    push_probability: Real = 0.5
    seeds: Integer = 6
    first_seed: Integer = 0
    hops: Integer = 12
    settle_hops: Integer = 4
    backend: Text = "local"
    ray_address: Text | None = None
    workers: Integer = 2

    def __post_init__(self) -> None:
        from baselines.registry import known_policies

        require(len(self.policies) >= 1, "policies must name at least one policy")
        unknown = [p for p in self.policies if p not in known_policies()]
        require(not unknown, f"policies: unknown policy name(s) {unknown}; known: {', '.join(known_policies())}")
        require(len(set(self.policies)) == len(self.policies), f"policies must not repeat, got {list(self.policies)}")
        speeds = self.speeds_m_per_s
        require(len(speeds) >= 1 and all(b > a for a, b in itertools.pairwise(speeds)),
                f"speeds_m_per_s must list strictly increasing speeds, got {list(speeds)}")
        require(all(0.0 <= s <= MAX_SPEED_M_PER_S for s in speeds),
                f"speeds_m_per_s values must be in [0, {MAX_SPEED_M_PER_S:g}] m/s, got {list(speeds)}")
        require(0.0 < self.push_probability <= 1.0, f"push_probability must be in (0, 1], got {self.push_probability}")
        require(self.seeds >= 1, f"seeds must be >= 1, got {self.seeds}")
        require(self.first_seed >= 0, f"first_seed must be >= 0, got {self.first_seed}")
        require(1 <= self.hops <= MAX_HOPS_PER_CELL, f"hops must be in [1, {MAX_HOPS_PER_CELL}], got {self.hops}")
        require(0 <= self.settle_hops < self.hops, f"settle_hops must be in [0, hops - 1], got {self.settle_hops}")
        require(self.backend in BACKENDS, f"backend must be one of {', '.join(BACKENDS)}, got {self.backend!r}")
        require(self.ray_address is None or self.ray_address.strip() != "", "ray_address must not be empty")
        require(self.workers >= 1, f"workers must be >= 1, got {self.workers}")

    @property
    def seed_values(self) -> range:
        return range(self.first_seed, self.first_seed + self.seeds)


@parameters
class RobustnessFile:
    """A loaded robustness YAML: the grid, the nominal env overrides, the file, and the resolved ``policy`` gains."""

    robustness: RobustnessConfig
    env: tuple[tuple[Text, Any], ...]
    path: Path | None
    gains: PolicyConfig = dataclasses.field(default_factory=PolicyConfig)

    @property
    def env_overrides(self) -> dict[str, Any]:
        return dict(self.env)


def _named(where: str, load: Any, section: str) -> Any:
    """Run ``load``; a ConfigError that does not name ``where`` gets ``where: section:`` in front."""
    try:
        return load()
    except ConfigError as exc:
        message = str(exc)
        if where not in message:
            message = f"{where}: {section}: {message}"
        raise ConfigError(message) from exc


def _check_env(where: str, env: Mapping[str, Any], config: RobustnessConfig) -> None:
    """The env overrides must give a valid env and leave the disturbances to the grid."""
    nominal = _named(where, lambda: load_hopper_config(None, dict(env)), "env")
    require(not nominal.disturbances.any_on,
            f"{where}: env: the disturbances are the grid's (robustness.magnitudes); the env section must leave "
            f"them off")
    require(config.hops <= nominal.env.max_hops,
            f"{where}: robustness.hops must be <= the env's max_hops ({nominal.env.max_hops}), got {config.hops}")


def load_robustness_file(path: str | Path | None, overrides: Mapping[str, Any] | None = None) -> RobustnessFile:
    """Load and check a robustness YAML (None: the Python defaults), then ``section.key`` ``overrides``.

    ``overrides`` keys are ``robustness.<key>`` (``robustness.magnitudes`` as a whole mapping),
    ``policy.<key>`` or ``env.<SlipHopperEnv option>``. Raises :class:`ConfigError` naming the file (or
    the command line) and the key on an unknown section or key or a bad value.
    """
    if path is None:
        config = RobustnessFile(RobustnessConfig(), (), None)
    else:
        path = Path(path)
        check_sections(path, SECTIONS)
        grid = _named(str(path), lambda: load_section(RobustnessConfig, path, "robustness"), "robustness")
        gains = _named(str(path), lambda: load_policy_config(path), "policy")
        env = load_yaml(path).get("env") or {}
        if not isinstance(env, Mapping):
            raise ConfigError(f"{path}: env: expected a mapping of SlipHopperEnv options, got {env!r}")
        config = RobustnessFile(grid, tuple(sorted((str(k), v) for k, v in env.items())), path, gains)
    if overrides:
        mine, unknown = split_overrides(overrides, SECTIONS)
        if unknown:
            raise ConfigError(unknown_keys_message("command line", unknown, SECTIONS, what="section"))
        by_section: dict[str, dict[str, Any]] = {}
        for key, value in mine.items():
            section, _, name = str(key).partition(".")
            by_section.setdefault(section, {})[name] = value
        grid = replace_checked(config.robustness, by_section.get("robustness", {}), "command line: robustness")
        gains = replace_checked(config.gains, by_section.get("policy", {}), "command line: policy")
        env = {**config.env_overrides, **by_section.get("env", {})}
        config = dataclasses.replace(config, robustness=grid, gains=gains, env=tuple(sorted(env.items())))
    _check_env(str(config.path or "command line"), config.env_overrides, config.robustness)
    return config


def with_overrides(config: RobustnessFile, **overrides: Any) -> RobustnessFile:
    """``config`` with command-line values for ``robustness`` keys (``backend``, ``workers``, ...), checked."""
    given = {k: v for k, v in overrides.items() if v is not None}
    if not given:
        return config
    try:
        grid = dataclasses.replace(config.robustness, **given)
    except ConfigError as exc:
        raise ConfigError(f"command line: {exc}") from exc
    return dataclasses.replace(config, robustness=grid)
