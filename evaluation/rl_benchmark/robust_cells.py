"""The robust track's test runs: one row policy (an analytic policy, a shipped model or one seed of a trained
learner) at one constant target speed under one test condition from one seed, and the row it gives.

A *condition* is a named mix at a band of speeds (``field-mild 10-15``: its runs pool the band's speeds) or a
disturbance family at one magnitude (``stairs_m 0.03``). Paired runs: at one condition, speed and seed every
row meets the same seeded disturbance sequence (the env draws every hop's disturbances from a generator of
its own seeded by ``reset(seed)``: :class:`slip_env.disturbances.DisturbanceDraws`), so falls compare pair by
pair (McNemar's test against TMM). A learner's runs are split over its seeds (test seed index ``i`` on seed
model ``i mod runs``): its pooled row pairs run for run with TMM's.
"""

from __future__ import annotations

import dataclasses
import os
from collections.abc import Mapping, Sequence
from typing import Any

from evaluation.rl_benchmark.robust_config import RobustTrackConfig, RobustTrackFile
from evaluation.shared.cell_outcome import RESULT_COLUMNS, csv_text
from evaluation.shared.disturbance_families import family_env_kwargs, scripted_ground
from evaluation.shared.grid_cell import GridCell, measure_cell
from evaluation.shared.journal import Row

#: A row's coordinates, in CSV order: ``row`` the report's row name, ``policy`` its registry name, ``model_seed``
#: the training seed of a learner's model (-1 for the other rows), ``condition`` its name, ``family`` the mix or
#: the disturbance family, ``magnitude`` in that family's unit (1 for a mix).
GRID_COLUMNS: tuple[str, ...] = ("row", "policy", "model_seed", "condition", "family", "magnitude", "speed_m_per_s",
                                 "seed")
#: Every column of a run's row.
ROBUST_COLUMNS: tuple[str, ...] = (*GRID_COLUMNS, *RESULT_COLUMNS, "fingerprint")
#: The columns two runs of the same cells agree on exactly (all but the wall time).
DETERMINISTIC_COLUMNS: tuple[str, ...] = tuple(c for c in ROBUST_COLUMNS if c != "wall_time_s")
#: The magnitude a mix's condition records.
MIX_MAGNITUDE = 1.0


@dataclasses.dataclass(frozen=True)
class Condition:
    """One test condition: its name, its family (a mix or a disturbance family), magnitude, speeds, seeds, hops,
    env keywords and scripted ground; ``top``: the family's top magnitude (the held-out verdict point)."""

    name: str
    family: str
    magnitude: float
    speeds_m_per_s: tuple[float, ...]
    seeds: tuple[int, ...]
    hops: int
    env_kwargs: tuple[tuple[str, Any], ...]
    ground_heights_m: tuple[float, ...] | None = None
    top: bool = False
    is_mix: bool = False


def conditions(track: RobustTrackConfig) -> list[Condition]:
    """Every test condition, in report order: each mix at each speed band, then each family's magnitude sweep."""
    out = []
    for mix in track.mixes:
        for band, speeds in track.mix_speed_bands.items():
            out.append(Condition(f"{mix} {band} m/s", mix, MIX_MAGNITUDE, tuple(float(s) for s in speeds),
                                 tuple(track.test_seeds(track.mix_seeds)), track.mix_hops,
                                 (("field_preset", mix),), top=True, is_mix=True))
    for family, magnitudes in track.families.items():
        for magnitude in magnitudes:
            top = magnitude == magnitudes[-1]
            kwargs = family_env_kwargs(family, float(magnitude), track.push_probability)
            out.append(Condition(f"{family} {magnitude:g}", family, float(magnitude),
                                 tuple(float(s) for s in track.family_speeds),
                                 tuple(track.test_seeds(track.family_seeds if top else track.sweep_seeds)),
                                 track.family_hops, tuple(sorted(kwargs.items())),
                                 scripted_ground(family, float(magnitude), track.scripted_step_hop), top=top))
    return out


@dataclasses.dataclass(frozen=True)
class RobustCell(GridCell):
    """One run: a :class:`evaluation.shared.grid_cell.GridCell` of a row under a condition."""

    row: str
    condition: str
    family: str
    magnitude: float
    model_seed: int = -1


@dataclasses.dataclass(frozen=True)
class RowPolicy:
    """A row of the report: its name, its registry policy and its models (``(seed, zip)``; none for a row
    that is its registry policy as shipped)."""

    name: str
    policy: str
    models: tuple[tuple[int, str], ...] = ()


def row_policies(config: RobustTrackFile, trained: Mapping[str, Sequence[tuple[int, str]]]) -> list[RowPolicy]:
    """The rows in report order: the track's ``policies``, then each learner with its finished runs' models."""
    rows = [RowPolicy(name, name) for name in config.track.policies]
    for name in config.track.learners:
        models = tuple((int(seed), os.path.abspath(path)) for seed, path in trained.get(name, ()))
        if models:
            rows.append(RowPolicy(name, config.learner_configs[name].learner.name, models))
    return rows


def make_cells(config: RobustTrackFile, rows: Sequence[RowPolicy]) -> list[RobustCell]:
    """Every run of the track, in report order: row, condition, speed, seed (a learner's seed split over its models)."""
    from evaluation.shared.fingerprint import fingerprint_parts, identity_digest
    from slip_env.config import load_hopper_config

    track = config.track
    cells = []
    settings = [(c, dataclasses.asdict(load_hopper_config(None, dict(c.env_kwargs)))) for c in conditions(track)]
    for row in rows:
        models: Sequence[tuple[int, str | None]] = row.models or ((-1, None),)
        parts = {seed: fingerprint_parts(row.policy, None, path) for seed, path in models}
        for condition, env_config in settings:
            for speed in condition.speeds_m_per_s:
                for index, seed in enumerate(condition.seeds):
                    model_seed, model_path = models[index % len(models)]
                    identity = {**parts[model_seed], "env_config": env_config, "speed": speed,
                                "hops": condition.hops, "settle_hops": track.settle_hops, "seed": seed,
                                "ground_heights_m": None if condition.ground_heights_m is None
                                else list(condition.ground_heights_m),
                                "columns": ROBUST_COLUMNS, "row": row.name, "condition": condition.name}
                    cells.append(RobustCell(
                        policy=row.policy, speed_m_per_s=speed, seed=int(seed), hops=condition.hops,
                        settle_hops=track.settle_hops, env_kwargs=condition.env_kwargs, model_path=model_path,
                        fingerprint=identity_digest(identity), ground_heights_m=condition.ground_heights_m,
                        row=row.name, condition=condition.name, family=condition.family,
                        magnitude=condition.magnitude, model_seed=model_seed))
    return cells


def execute_cell(cell: RobustCell) -> Row:
    """Run one cell in this process (a backend's worker) and return its row of :data:`ROBUST_COLUMNS`."""
    measured = measure_cell(cell)
    values = {"row": cell.row, "policy": cell.policy, "model_seed": cell.model_seed, "condition": cell.condition,
              "family": cell.family, "magnitude": cell.magnitude, "speed_m_per_s": cell.speed_m_per_s,
              "seed": cell.seed, **measured, "fingerprint": cell.fingerprint}
    return {name: csv_text(values[name]) for name in ROBUST_COLUMNS}
