"""``benchmarks/generalist_seeds.py``, the robot family page's per-seed generalist table: its criteria on a
hand-made sweep, its seed-choosing rule, and its refusals (the sweeps and trainings it drives are the
jobs' own, tested with them)."""

from __future__ import annotations

import json
from pathlib import Path
from types import ModuleType

import pytest
from benchmark_scripts import benchmark_module

from evaluation.sweep.sweep_rows import SWEEP_COLUMNS, format_csv


def seeds_module() -> ModuleType:
    return benchmark_module("generalist_seeds")


def row(policy: str, speed: float, fell: bool, settled_rmse: float, mass: float = 30.0) -> dict[str, str]:
    values = {column: "0" for column in SWEEP_COLUMNS}
    values.update(policy=policy, speed_m_per_s=repr(speed), leg_rest_length_m="0.6", mass_kg=repr(mass), seed="0",
                  fell="1" if fell else "0", speed_rmse_settled_m_per_s=repr(settled_rmse))
    return values


def test_criteria_of_a_hand_made_sweep(tmp_path: Path) -> None:
    """TMM holds 1, 5 and 9 m/s and falls at 13; the generalist is 0.01 m/s worse at 1 m/s (inside the
    0.02 m/s margin), 0.05 m/s worse at 5 m/s (over it), falls at 9 m/s, and is not scored at 13 m/s."""
    seeds = seeds_module()
    rows = [row("tmm", 1.0, False, 0.10), row("tmm", 5.0, False, 0.20), row("tmm", 9.0, False, 0.30),
            row("tmm", 13.0, True, 0.0),
            row("ppo-generalist", 1.0, False, 0.11), row("ppo-generalist", 5.0, False, 0.25),
            row("ppo-generalist", 9.0, True, 0.0), row("ppo-generalist", 13.0, True, 0.0)]
    (tmp_path / "sweep.csv").write_text(format_csv(rows))
    figures = seeds.criteria(tmp_path / "sweep.csv")
    assert figures["held_by_tmm"] == 3
    assert [cell[0] for cell in figures["fell"]] == ["9.0"]
    assert [cell[0] for cell in figures["over_margin"]] == ["5.0"]
    assert figures["mean_tmm"] == pytest.approx((0.10 + 0.20 + 0.30) / 3)
    assert figures["mean_generalist"] == pytest.approx((0.11 + 0.25) / 2)
    assert seeds.choice_key({"validation": figures}) == (2, pytest.approx(0.18))

    cells = seeds.table_row({"seed": 1002, "speed_reward_m_per_s": 0.25, "best_hops": 87552, "validation": figures,
                             "shipped_sweep": figures, "profile_ratios": [0.61, 0.584, 0.3249], "profile_falls": 1},
                            chosen=True, shipped=False)
    assert cells == ["0.25 m/s, 1002", "87,552", "2 of 3, 0.90 x", "yes", "1 of 3", "1 (5 m/s, 0.6 m, 30 kg)",
                     "0.180 vs 0.200 m/s = 0.90 x", "0.61 / 0.58 / 0.32, falls 1 of 9"]
    assert len(cells) == len(seeds.COLUMNS)


def test_an_unfinished_seed_is_refused(tmp_path: Path) -> None:
    seeds = seeds_module()
    seed_dir = tmp_path / "runs" / "seed-1000"
    (seed_dir / "best").mkdir(parents=True)
    (seed_dir / "best" / "best_model.zip").write_bytes(b"")
    (seed_dir / "status.json").write_text(json.dumps({"status": "running"}))
    with pytest.raises(ValueError, match="seed-1000: not a finished slip-bench train seed"):
        seeds.seed_figures(seed_dir, tmp_path / "out")
    assert not (tmp_path / "out").exists()


def test_a_table_it_did_not_write_is_not_replaced(tmp_path: Path) -> None:
    seeds = seeds_module()
    (tmp_path / "generalist.md").write_text("my notes\n")
    with pytest.raises(ValueError, match="generalist.md exists and was not written by this script"):
        seeds.main([str(tmp_path / "runs"), "--out", str(tmp_path)])
    assert (tmp_path / "generalist.md").read_text() == "my notes\n"
