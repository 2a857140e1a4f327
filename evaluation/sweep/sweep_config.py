"""The sections of ``configs/sweep.yaml``: what ``slip-bench sweep`` maps, strictly validated.

Three top-level sections: ``sweep`` (:class:`SweepConfig`: the grid and how to run it), ``policy``
(the analytic policies' gains, :class:`baselines.policies.PolicyConfig`, as in ``evaluation.yaml``) and
``env`` (``SlipHopperEnv`` keyword overrides applied to every cell; they define the *nominal* robot).
Every bad key or value raises :class:`slip_common.config.ConfigError` naming the file, the key and what
is allowed, before any cell runs.
"""

from __future__ import annotations

import dataclasses
import itertools
import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from evaluation.shared import grid_config
from evaluation.shared.grid_config import GridFile, GridSection
from slip_common.config import ConfigError, require
from slip_env.config import HOPPER_BOUNDS, SlipHopperConfig, load_hopper_config
from slip_env.robot_family import SIMILAR_LEG_LENGTHS, scalable_lengths, similar_robot_overrides
from slip_env.validation import MAX_SPEED_M_PER_S
from slip_model.params import Integer, Real, Text, parameters

#: The top-level sections a sweep YAML may hold.
SECTIONS = ("sweep", "policy", "env")
GRIDS = ("cross", "full")


def _increasing(values: tuple[float, ...], name: str, low: float, high: float, unit: str) -> None:
    require(len(values) >= 1, f"{name} must list at least one value")
    increasing = all(b > a for a, b in itertools.pairwise(values))
    require(increasing, f"{name} must be strictly increasing, got {list(values)}")
    bad = [v for v in values if not low <= v <= high]
    require(not bad, f"{name} values must be in [{low:g}, {high:g}] {unit}, got {bad}")


@parameters
class SweepConfig(GridSection):
    """The grid of a robustness sweep and how to run it (section ``sweep``).

    A *cell* is one policy at one constant target speed on one robot with one seed: ``hops`` hops from
    ``reset(seed)`` (the start speed is the target plus the env's seeded noise), or fewer if it falls.
    The *robot points*: with ``grid: cross`` each listed leg rest length at the nominal mass and each
    listed mass at the nominal leg (one parameter varied at a time through the nominal robot, the env
    section's values); with ``grid: full`` every (leg length, mass) pair. A leg of rest length ``L`` has
    every length in ``scale_with_leg`` scaled by ``L / L_nominal`` (a geometrically similar leg and hop:
    a 0.45 m leg cannot keep a 0.3 m thigh and 0.25 m of travel), which must give a valid hopper.

    ``settle_hops``: hops at the start of a cell left out of the settled speed RMSE. ``workers``: local
    processes, or CPUs of a Ray instance started here; ``ray_address``: a running Ray cluster to use
    instead (``backend: ray``), e.g. ``auto`` or ``ray://head:10001``.
    """

    policies: tuple[Text, ...] = ("tmm", "hmm", "numerical", "table", "ppo-residual", "ppo-generalist")
    speeds_m_per_s: tuple[Real, ...] = (1.0, 3.0, 5.0, 7.0, 9.0, 11.0, 13.0, 15.0)
    leg_rest_lengths_m: tuple[Real, ...] = (0.45, 0.6, 0.75, 0.9)
    masses_kg: tuple[Real, ...] = (15.0, 30.0, 45.0, 60.0, 75.0)
    grid: Text = "cross"
    seeds: Integer = 1
    first_seed: Integer = 0
    hops: Integer = 20
    settle_hops: Integer = 6
    scale_with_leg: tuple[Text, ...] = SIMILAR_LEG_LENGTHS
    backend: Text = "local"
    ray_address: Text | None = None
    workers: Integer = 2

    def __post_init__(self) -> None:
        grid_config.check_policies(self.policies)
        _increasing(self.speeds_m_per_s, "speeds_m_per_s", 0.0, MAX_SPEED_M_PER_S, "m/s")
        _increasing(self.leg_rest_lengths_m, "leg_rest_lengths_m", *HOPPER_BOUNDS["leg_rest_length_m"][:2], "m")
        _increasing(self.masses_kg, "masses_kg", *HOPPER_BOUNDS["mass_kg"][:2], "kg")
        require(self.grid in GRIDS, f"grid must be one of {', '.join(GRIDS)}, got {self.grid!r}")
        grid_config.check_cell_episodes(self.seeds, self.first_seed, self.hops, self.settle_hops)
        lengths = scalable_lengths()
        bad = [k for k in self.scale_with_leg if k not in lengths]
        require(not bad, f"scale_with_leg: {bad} are not scalable lengths; allowed: {', '.join(lengths)}")
        grid_config.check_backend(self.backend, self.ray_address, self.workers)


@parameters
class SweepFile(GridFile):
    """A loaded sweep YAML: the grid, the nominal env overrides, the file, and the resolved ``policy`` gains."""

    sweep: SweepConfig = dataclasses.field(default_factory=SweepConfig)


def load_sweep_file(path: str | Path | None, overrides: Mapping[str, Any] | None = None) -> SweepFile:
    """Load and check a sweep YAML (None: the Python defaults), then ``section.key`` ``overrides``.

    ``overrides`` keys are ``sweep.<key>``, ``policy.<key>`` or ``env.<SlipHopperEnv option>`` (the file's
    own sections). Raises :class:`ConfigError` naming the file (or the command line) and the key on an
    unknown section or key, a bad value, a bad ``env`` override, or a grid point that gives no valid hopper.
    """
    config = grid_config.load_grid_file(SweepFile, SweepConfig, "sweep", SECTIONS, path, overrides,
                                        check_env=_check_env)
    check_robot_points(config)
    return config


def _check_env(where: str | Path, env: Mapping[str, Any]) -> None:
    """The env options (of the file ``where``, or of the command line merged with the file's) give a valid hopper."""
    grid_config.named(where, lambda: load_hopper_config(None, env), "env")


def with_overrides(config: SweepFile, **overrides: Any) -> SweepFile:
    """``config`` with command-line values for ``sweep`` keys, checked like the file (errors name the flag)."""
    changed = grid_config.with_grid_values(config, "sweep", **overrides)
    if changed is not config:
        check_robot_points(changed)
    return changed


def nominal_config(config: SweepFile) -> SlipHopperConfig:
    """The env config of the nominal robot (the YAML env defaults plus the ``env`` section)."""
    return load_hopper_config(None, config.env_overrides)


def robot_points(config: SweepFile) -> list[tuple[float, float]]:
    """``(leg_rest_length_m, mass_kg)`` of every robot of the grid, leg-major, ascending, without repeats."""
    sweep, nominal = config.sweep, nominal_config(config).hopper
    if sweep.grid == "full":
        points = set(itertools.product(sweep.leg_rest_lengths_m, sweep.masses_kg))
    else:
        points = {(leg, nominal.mass_kg) for leg in sweep.leg_rest_lengths_m}
        points |= {(nominal.leg_rest_length_m, mass) for mass in sweep.masses_kg}
    return sorted(points)


def robot_overrides(config: SweepFile, leg_rest_length_m: float, mass_kg: float) -> dict[str, Any]:
    """The SlipHopperEnv keywords of one robot point: the ``env`` section, then the leg, mass and scaled lengths
    (:func:`slip_env.robot_family.similar_robot_overrides`)."""
    similar = similar_robot_overrides(nominal_config(config), leg_rest_length_m, mass_kg, config.sweep.scale_with_leg)
    return {**config.env_overrides, **similar}


def check_robot_points(config: SweepFile) -> None:
    """Every robot point must give a valid hopper; the error names the file, the key and the value."""
    where = f"{config.path}: sweep" if config.path is not None else "sweep (defaults)"
    max_hops = nominal_config(config).env.max_hops
    require(config.sweep.hops <= max_hops, f"{where}.hops: must be <= the env's max_hops ({max_hops}), "
            f"got {config.sweep.hops}")
    for leg, mass in robot_points(config):
        try:
            load_hopper_config(None, robot_overrides(config, leg, mass))
        except ConfigError as exc:
            key = "leg_rest_lengths_m" if not math.isclose(leg, nominal_config(config).hopper.leg_rest_length_m) \
                else "masses_kg"
            raise ConfigError(
                f"{where}.{key}: the robot with leg_rest_length_m={leg:g}, mass_kg={mass:g} "
                f"(lengths {', '.join(config.sweep.scale_with_leg) or 'none'} scaled with the leg) is no valid "
                f"hopper: {exc}"
            ) from exc
