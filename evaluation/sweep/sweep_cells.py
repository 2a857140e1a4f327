"""The cells of a sweep: what one cell is, the grid of them, and running one (what a backend's worker does).

Each *cell* (:class:`Cell`) is one policy holding one constant target speed
(:class:`slip_env.profiles.ConstantProfile`) for ``hops`` hops on one robot (leg rest length, body
mass: ``SlipHopperEnv`` keyword overrides, which the analytic policies read back from the env) from
``reset(seed)``; its row (:data:`evaluation.sweep.sweep_rows.SWEEP_COLUMNS`) says whether it fell,
after how many hops, how well it tracked the speed and the stance time, and how long it took. A cell
is deterministic from its seed and carries everything it needs, so it runs alike on any backend.
"""

from __future__ import annotations

import dataclasses
import os

from evaluation.shared.cell_outcome import csv_text
from evaluation.shared.grid_cell import GridCell, measure_cell
from evaluation.sweep.sweep_config import SweepFile, robot_overrides, robot_points
from evaluation.sweep.sweep_rows import SWEEP_COLUMNS, Row


@dataclasses.dataclass(frozen=True)
class Cell(GridCell):
    """One cell of the grid: a :class:`evaluation.shared.grid_cell.GridCell` on one robot (SI units)."""

    leg_rest_length_m: float
    mass_kg: float


def make_cells(config: SweepFile, model_path: str | None = None) -> list[Cell]:
    """Every cell of the grid, in report order: policy (as listed), leg length, mass, speed, seed."""
    from evaluation.shared.fingerprint import fingerprint_parts, identity_digest
    from slip_env.config import load_hopper_config

    sweep = config.sweep
    gains = config.gains
    model_path = None if model_path is None else os.path.abspath(model_path)
    robots = [(leg, mass, tuple(sorted(robot_overrides(config, leg, mass).items())))
              for leg, mass in robot_points(config)]
    env_configs = {kwargs: dataclasses.asdict(load_hopper_config(None, dict(kwargs))) for _, _, kwargs in robots}
    cells = []
    for policy in sweep.policies:
        parts = fingerprint_parts(policy, gains, model_path)
        for leg, mass, kwargs in robots:
            for speed in sweep.speeds_m_per_s:
                for seed in sweep.seed_values:
                    identity = {
                        **parts, "env_config": env_configs[kwargs], "speed": speed, "hops": sweep.hops,
                        "settle_hops": sweep.settle_hops, "seed": seed, "columns": SWEEP_COLUMNS,
                    }
                    digest = identity_digest(identity)
                    cells.append(Cell(policy=policy, speed_m_per_s=float(speed), leg_rest_length_m=float(leg),
                                      mass_kg=float(mass), seed=int(seed), hops=sweep.hops,
                                      settle_hops=sweep.settle_hops, env_kwargs=kwargs, gains=gains,
                                      model_path=model_path, fingerprint=digest))
    return cells


def execute_cell(cell: Cell) -> Row:
    """Run one cell in this process (a backend's worker) and return its row of :data:`SWEEP_COLUMNS`."""
    values = {
        "policy": cell.policy, "speed_m_per_s": cell.speed_m_per_s, "leg_rest_length_m": cell.leg_rest_length_m,
        "mass_kg": cell.mass_kg, "seed": cell.seed, **measure_cell(cell), "fingerprint": cell.fingerprint,
    }
    return {name: csv_text(values[name]) for name in SWEEP_COLUMNS}
