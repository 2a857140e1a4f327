"""The cells of the robustness benchmark: what one cell is, the grid of them, running one, and the row it gives.

Each *cell* (:class:`Cell`) is one policy holding one constant target speed for ``hops`` hops from
``reset(seed)`` with one disturbance at one magnitude (``SlipHopperEnv`` keywords of
:mod:`slip_env.disturbances`); the undisturbed cells (disturbance ``"none"``, magnitude 0) are run once
and are every curve's first point. A cell is deterministic from its seed and carries everything it
needs, so it runs alike on any backend.

Paired runs: at one grid point (disturbance, magnitude, speed) every row policy runs the same seeds
with the same disturbance keywords, and the env draws a fixed set of disturbance numbers per hop from a
generator of its own seeded by ``reset(seed)`` (:class:`slip_env.disturbances.DisturbanceDraws`), so
hop k of seed s meets the same ground, push, spring and noise draws whichever policy hops. Why: the
policies' falls can then be compared pair by pair (McNemar's test), not only as two independent rates.
"""

from __future__ import annotations

import dataclasses
import os
from typing import Any

import gymnasium as gym

from evaluation.robustness.robustness_config import (
    UNDISTURBED,
    RobustnessFile,
    scripted_ground,
)
from evaluation.shared.cell_outcome import RESULT_COLUMNS, csv_text
from evaluation.shared.disturbance_families import family_env_kwargs
from evaluation.shared.grid_cell import GridCell, measure_cell
from evaluation.shared.journal import Row

#: The grid coordinates of a cell, in CSV order: ``disturbance`` is the env keyword of the magnitude
#: (or ``"none"``), ``magnitude`` in that keyword's unit.
GRID_COLUMNS: tuple[str, ...] = ("policy", "disturbance", "magnitude", "speed_m_per_s", "seed")
#: Besides the shared outcome: ``pushes_applied`` the pushes the episode received.
ROBUSTNESS_COLUMNS: tuple[str, ...] = (*GRID_COLUMNS, *RESULT_COLUMNS, "pushes_applied", "fingerprint")
#: The columns two runs of the same cells must agree on exactly (all but the wall time).
DETERMINISTIC_COLUMNS: tuple[str, ...] = tuple(c for c in ROBUSTNESS_COLUMNS if c != "wall_time_s")


@dataclasses.dataclass(frozen=True)
class Cell(GridCell):
    """One cell of the grid: a :class:`evaluation.shared.grid_cell.GridCell` under one disturbance at one magnitude."""

    disturbance: str
    magnitude: float
    #: The row's ``policy`` column: a reference policy's row name, "" = ``policy`` itself.
    label: str = ""

    @property
    def row_policy(self) -> str:
        """The name the row gives this cell's policy (a reference policy's row name, else the policy)."""
        return self.label or self.policy


def disturbance_points(config: RobustnessFile) -> list[tuple[str, float]]:
    """``(disturbance, magnitude)`` of every grid point: the undisturbed one first, then each swept one."""
    points = [(UNDISTURBED, 0.0)]
    for name, values in config.robustness.families():
        points += [(name, float(value)) for value in values]
    return points


def disturbance_kwargs(config: RobustnessFile, disturbance: str, magnitude: float) -> dict[str, Any]:
    """The env keywords of one grid point: the ``env`` section plus the disturbance at its magnitude (a mix:
    every keyword of the mix)."""
    kwargs = config.env_overrides
    if disturbance in config.robustness.mixes:
        kwargs.update(config.robustness.mixes[disturbance])
    elif disturbance != UNDISTURBED:
        kwargs.update(family_env_kwargs(disturbance, magnitude, config.robustness.push_probability))
    return kwargs


def row_policies(config: RobustnessFile) -> list[tuple[str, str, dict[str, Any]]]:
    """``(row name, registered policy, extra env keywords)`` of every row policy, in report order:
    ``policies`` (no extra keywords), then ``reference_policies``."""
    grid = config.robustness
    rows: list[tuple[str, str, dict[str, Any]]] = [(policy, policy, {}) for policy in grid.policies]
    rows += [(name, ref.policy, dict(ref.env)) for name, ref in grid.reference_policies.items()]
    return rows


def make_cells(config: RobustnessFile, model_path: str | None = None) -> list[Cell]:
    """Every cell of the grid, in report order: row policy (as listed), disturbance point, speed, seed.

    Every row policy runs the same seeds at each point (paired runs, see the module docstring); a
    reference policy's extra env keywords are laid over the point's.
    """
    from evaluation.shared.fingerprint import fingerprint_parts, identity_digest
    from slip_env.config import load_hopper_config

    grid = config.robustness
    model_path = None if model_path is None else os.path.abspath(model_path)
    points = [(disturbance, magnitude, disturbance_kwargs(config, disturbance, magnitude),
               scripted_ground(disturbance, magnitude, grid.scripted_step_hop))
              for disturbance, magnitude in disturbance_points(config)]
    cells = []
    for label, policy, extra_env in row_policies(config):
        parts = fingerprint_parts(policy, config.gains, model_path)
        for disturbance, magnitude, point_kwargs, ground in points:
            kwargs = tuple(sorted({**point_kwargs, **extra_env}.items()))
            env_config = dataclasses.asdict(load_hopper_config(None, dict(kwargs)))
            scripted = ground is not None
            hops = grid.scripted_hops if scripted else grid.hops
            seeds = grid.scripted_seed_values if scripted else grid.seed_values
            for speed in grid.speeds_m_per_s:
                for seed in seeds:
                    identity = {
                        **parts, "env_config": env_config, "speed": speed, "hops": hops,
                        "settle_hops": grid.settle_hops, "seed": seed, "columns": ROBUSTNESS_COLUMNS,
                    }
                    if ground is not None:
                        identity["ground_heights_m"] = list(ground)
                    if label != policy:
                        identity["row_policy"] = label
                    digest = identity_digest(identity)
                    cells.append(Cell(policy=policy, disturbance=disturbance, magnitude=magnitude,
                                      speed_m_per_s=float(speed), seed=int(seed), hops=hops,
                                      settle_hops=grid.settle_hops, env_kwargs=kwargs, gains=config.gains,
                                      model_path=model_path, fingerprint=digest, ground_heights_m=ground,
                                      label="" if label == policy else label))
    return cells


def execute_cell(cell: Cell) -> Row:
    """Run one cell in this process (a backend's worker) and return its row of :data:`ROBUSTNESS_COLUMNS`."""
    pushes = [0]
    measured = measure_cell(cell, wrap=lambda env: _PushCounter(env, pushes))
    values = {
        "policy": cell.row_policy, "disturbance": cell.disturbance, "magnitude": cell.magnitude,
        "speed_m_per_s": cell.speed_m_per_s, "seed": cell.seed, **measured, "pushes_applied": pushes[0],
        "fingerprint": cell.fingerprint,
    }
    return {name: csv_text(values[name]) for name in ROBUSTNESS_COLUMNS}


class _PushCounter(gym.Wrapper):
    """The env as the episode loop sees it, counting the hops whose ``info`` reports a push."""

    def __init__(self, env: gym.Env, count: list[int]) -> None:
        super().__init__(env)
        self._count = count

    def step(self, action: Any) -> Any:
        result = self.env.step(action)
        self._count[0] += int(result[4].get("push_impulse_n_s", 0.0) != 0.0)
        return result
