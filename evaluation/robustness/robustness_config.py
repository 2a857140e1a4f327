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

from evaluation.shared import grid_config
from evaluation.shared.disturbance_families import (
    CURB_DOWN,
    CURB_UP,
    DISTURBANCES,
    MAGNITUDE_HIGH,
    RANDOM_DISTURBANCES,
    RANDOM_WALK,
    SCRIPTED_GROUND,
    STAIR_STEPS,
    STAIRS,
    scripted_ground,
)
from evaluation.shared.grid_config import GridFile, GridSection
from slip_common.config import require
from slip_env.config import load_hopper_config
from slip_env.disturbances import FIELD_PRESETS
from slip_env.validation import MAX_SPEED_M_PER_S
from slip_model.params import Integer, Real, Text, parameters

#: The top-level sections a robustness YAML may hold.
SECTIONS = ("robustness", "policy", "env")
#: The disturbance families and their scripted grounds are :mod:`evaluation.shared.disturbance_families`'s
#: (the robust RL track tests the same ones); re-exported here under their old names.
__all__ = [
    "CURB_DOWN", "CURB_UP", "DISTURBANCES", "MAGNITUDE_HIGH", "RANDOM_DISTURBANCES", "RANDOM_WALK",
    "SCRIPTED_GROUND", "STAIRS", "STAIR_STEPS", "scripted_ground",
]
#: The grid's name of the undisturbed cells (magnitude 0 of every disturbance, run once).
UNDISTURBED = "none"
#: The one magnitude of a named disturbance mix (its cells set every keyword of the mix at once).
MIX_MAGNITUDE = 1.0
#: The policy the paired test (McNemar) compares every other row policy with.
PAIRED_BASELINE = "tmm"
#: The named disturbance mixes of the defaults: the env's field presets (slip_env.disturbances.FIELD_PRESETS).
DEFAULT_MIXES: dict[str, dict[str, str]] = {name: {"field_preset": name} for name in FIELD_PRESETS}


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
    random_walk_std_m: tuple[Real, ...] = (0.01, 0.02, 0.04)
    curb_down_m: tuple[Real, ...] = (0.02, 0.04, 0.06, 0.09, 0.12, 0.15)
    curb_up_m: tuple[Real, ...] = (0.02, 0.04, 0.06, 0.09, 0.12, 0.15)
    stairs_m: tuple[Real, ...] = (0.03,)

    def __post_init__(self) -> None:
        for name in DISTURBANCES:
            values = getattr(self, name)
            high = MAGNITUDE_HIGH[name]
            require(all(b > a for a, b in itertools.pairwise(values)),
                    f"magnitudes.{name} must be strictly increasing, got {list(values)}")
            bad = [v for v in values if not 0.0 < v <= high]
            require(not bad, f"magnitudes.{name} values must be in (0, {high:g}], got {bad} (0 is always run)")

    def swept(self) -> list[tuple[str, tuple[float, ...]]]:
        """``(disturbance, magnitudes)`` of every swept disturbance, in :data:`DISTURBANCES` order."""
        return [(name, tuple(getattr(self, name))) for name in DISTURBANCES if getattr(self, name)]


@parameters
class ReferencePolicy:
    """A row policy beside the blind ones: the registered ``policy`` run on the env with extra ``env`` keywords.

    Why: a privileged reference (e.g. a policy that sees the ground ahead) bounds what the blind policies
    could reach, on the very same seeded disturbance sequences. ``env`` holds any ``SlipHopperEnv``
    keywords; they are checked against the env's options when the file is loaded.
    """

    policy: Text = "tmm"
    env: dict[Text, Any] = dataclasses.field(default_factory=dict)


@parameters
class RobustnessConfig(GridSection):
    """The grid of the robustness benchmark and how to run it (section ``robustness``).

    A *cell* is one policy at one constant target speed under one disturbance at one magnitude with one
    seed: ``hops`` hops from ``reset(seed)``, or fewer if it falls. ``push_probability``: the chance per
    hop of a push in the push cells. ``settle_hops``: hops left out of the settled speed RMSE.
    ``workers``: local processes, or CPUs of a Ray instance started here; ``ray_address``: a running
    Ray cluster instead (``backend: ray``). The scripted-ground cells (curbs, stairs) are deterministic
    but for the start's noise: they run ``scripted_seeds`` seeds (from ``first_seed``) of
    ``scripted_hops`` hops, the floor moving under landing ``scripted_step_hop + 1``.
    ``reference_policies``: extra row policies (:class:`ReferencePolicy`), by row name, run beside
    ``policies``. ``mixes``: named disturbance mixes (env keyword -> value, checked by the env), each a family
    of its own with the one magnitude :data:`MIX_MAGNITUDE`, run at every speed and seed.
    """

    policies: tuple[Text, ...] = ("tmm", "hmm", "numerical", "table", "ppo-residual")
    speeds_m_per_s: tuple[Real, ...] = (3.0, 6.0, 9.0, 12.0, 13.0, 15.0)
    magnitudes: Magnitudes = dataclasses.field(default_factory=Magnitudes)
    push_probability: Real = 0.5
    seeds: Integer = 3
    first_seed: Integer = 0
    hops: Integer = 30
    settle_hops: Integer = 4
    scripted_seeds: Integer = 1
    scripted_hops: Integer = 20
    scripted_step_hop: Integer = 8
    backend: Text = "local"
    ray_address: Text | None = None
    workers: Integer = 2
    reference_policies: dict[Text, ReferencePolicy] = dataclasses.field(default_factory=dict)
    mixes: dict[Text, dict[Text, Any]] = dataclasses.field(
        default_factory=lambda: {name: dict(mix) for name, mix in DEFAULT_MIXES.items()})

    def __post_init__(self) -> None:
        grid_config.check_policies(self.policies)
        for name, reference in self.reference_policies.items():
            require(name not in self.policies,
                    f"reference_policies: {name!r} is already a name in policies; choose another row name")
            grid_config.check_policies([reference.policy])
        for name, mix in self.mixes.items():
            require(name not in (*DISTURBANCES, UNDISTURBED),
                    f"mixes: {name!r} is a disturbance's own name; choose another mix name")
            require(bool(mix), f"mixes: {name!r} must set at least one env keyword")
        require(bool(self.families()), "magnitudes must sweep at least one disturbance, or mixes name one")
        speeds = self.speeds_m_per_s
        require(len(speeds) >= 1 and all(b > a for a, b in itertools.pairwise(speeds)),
                f"speeds_m_per_s must list strictly increasing speeds, got {list(speeds)}")
        require(all(0.0 <= s <= MAX_SPEED_M_PER_S for s in speeds),
                f"speeds_m_per_s values must be in [0, {MAX_SPEED_M_PER_S:g}] m/s, got {list(speeds)}")
        require(0.0 < self.push_probability <= 1.0, f"push_probability must be in (0, 1], got {self.push_probability}")
        grid_config.check_cell_episodes(self.seeds, self.first_seed, self.hops, self.settle_hops)
        grid_config.check_cell_episodes(self.scripted_seeds, self.first_seed, self.scripted_hops, self.settle_hops)
        require(0 <= self.scripted_step_hop < self.scripted_hops,
                f"scripted_step_hop must be in [0, scripted_hops), got {self.scripted_step_hop}")
        grid_config.check_backend(self.backend, self.ray_address, self.workers)

    @property
    def row_policies(self) -> tuple[str, ...]:
        """The ``policy`` column's names, in report order: ``policies``, then ``reference_policies``."""
        return (*self.policies, *self.reference_policies)

    def families(self) -> list[tuple[str, tuple[float, ...]]]:
        """``(family, magnitudes)`` of every swept disturbance (:meth:`Magnitudes.swept`), then each mix."""
        return [*self.magnitudes.swept(), *((name, (MIX_MAGNITUDE,)) for name in self.mixes)]

    @property
    def scripted_seed_values(self) -> range:
        """The seeds of the scripted-ground cells: ``scripted_seeds`` of them from ``first_seed``."""
        return range(self.first_seed, self.first_seed + self.scripted_seeds)


@parameters
class RobustnessFile(GridFile):
    """A loaded robustness YAML: the grid, the nominal env overrides, the file, and the resolved ``policy`` gains."""

    robustness: RobustnessConfig = dataclasses.field(default_factory=RobustnessConfig)


def _check_env(where: str, env: Mapping[str, Any], config: RobustnessConfig) -> None:
    """The env overrides must give a valid env and leave the disturbances to the grid."""
    nominal = grid_config.named(where, lambda: load_hopper_config(None, dict(env)), "env")
    require(not nominal.disturbances.any_on,
            f"{where}: env: the disturbances are the grid's (robustness.magnitudes); the env section must leave "
            f"them off")
    for name, mix in config.mixes.items():
        mixed = grid_config.named(where, lambda mix=mix: load_hopper_config(None, {**env, **mix}),
                                  f"robustness: mixes: {name}")
        require(mixed.disturbances.any_on, f"{where}: robustness: mixes: {name!r} turns no disturbance on")
    for name, reference in config.reference_policies.items():
        grid_config.named(where, lambda ref=reference: load_hopper_config(None, {**env, **ref.env}),
                          f"robustness: reference_policies: {name}: env")
    for key in ("hops", "scripted_hops"):
        hops = getattr(config, key)
        require(hops <= nominal.env.max_hops,
                f"{where}: robustness.{key} must be <= the env's max_hops ({nominal.env.max_hops}), got {hops}")


def load_robustness_file(path: str | Path | None, overrides: Mapping[str, Any] | None = None) -> RobustnessFile:
    """Load and check a robustness YAML (None: the Python defaults), then ``section.key`` ``overrides``.

    ``overrides`` keys are ``robustness.<key>`` (``robustness.magnitudes`` as a whole mapping),
    ``policy.<key>`` or ``env.<SlipHopperEnv option>``. Raises :class:`ConfigError` naming the file (or
    the command line) and the key on an unknown section or key or a bad value.
    """
    config = grid_config.load_grid_file(RobustnessFile, RobustnessConfig, "robustness", SECTIONS, path, overrides)
    _check_env(str(config.path or "command line"), config.env_overrides, config.robustness)
    return config


def with_overrides(config: RobustnessFile, **overrides: Any) -> RobustnessFile:
    """``config`` with command-line values for ``robustness`` keys (``backend``, ``workers``, ...), checked."""
    return grid_config.with_grid_values(config, "robustness", **overrides)
