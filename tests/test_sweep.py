"""``slip-bench sweep``: cells measured as an independent episode says, the local and Ray backends agree,
an interrupted or killed sweep resumes to the same sweep.csv, bad configs fail by file and key."""

from __future__ import annotations

import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import gymnasium as gym
import matplotlib.image
import numpy as np
import pytest
from grid_job_checks import check_an_interrupted_run_resumes, check_ray_gives_the_local_rows, deterministic, table

import slip_env  # noqa: F401
from baselines.registry import make_policy
from evaluation.sweep.sweep import run_sweep, work_dir_for
from evaluation.sweep.sweep_cells import execute_cell, make_cells
from evaluation.sweep.sweep_config import load_sweep_file, robot_points, with_overrides
from evaluation.sweep.sweep_report import heatmap_grid, where_it_falls
from evaluation.sweep.sweep_rows import DETERMINISTIC_COLUMNS, SWEEP_COLUMNS, CellJournal
from slip_bench.cli import main
from slip_common.atomic_io import is_report
from slip_common.config import ConfigError
from slip_env.profiles import ConstantProfile

REPO_ROOT = Path(__file__).resolve().parent.parent

#: 2 policies x 3 speeds x 2 leg lengths x 1 seed: raibert falls at 6 m/s, the learned policy loads torch.
SMALL = """\
sweep:
  policies: [raibert, ppo-residual]
  speeds_m_per_s: [2.0, 6.0, 10.0]
  leg_rest_lengths_m: [0.5, 0.6]
  masses_kg: [30.0]
  hops: 6
  settle_hops: 2
  workers: 2
"""


def _write(path: Path, text: str) -> Path:
    path.write_text(text)
    return path


@pytest.fixture(scope="module")
def small(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return _write(tmp_path_factory.mktemp("config") / "small.yaml", SMALL)


@pytest.fixture(scope="module")
def reference(small: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The small sweep, uninterrupted, on the local backend (2 processes): its report folder."""
    import stable_baselines3  # noqa: F401  (imported before the first pool: every forked worker inherits torch)

    out = tmp_path_factory.mktemp("reference") / "sweep"
    assert main(["sweep", "--config", str(small), "--out", str(out), "--no-progress"]) == 0
    return out


def test_shipped_config_varies_one_robot_parameter_at_a_time(configs_dir: Path) -> None:
    config = load_sweep_file(configs_dir / "sweep.yaml")
    assert config.sweep.grid == "cross"
    # one parameter at a time through the nominal 0.6 m, 30 kg robot
    points = robot_points(config)
    assert len(points) == len(config.sweep.leg_rest_lengths_m) + len(config.sweep.masses_kg) - 1
    assert all(leg == 0.6 or mass == 30.0 for leg, mass in points)


@pytest.mark.slow
def test_a_cell_measures_what_an_independent_episode_measures() -> None:
    """The row of a falling and of a holding cell against the env stepped by hand, metrics by numpy."""
    config = load_sweep_file(None)
    config = with_overrides(config, policies=("raibert", "tmm"), speeds_m_per_s=(7.0,), leg_rest_lengths_m=(0.5,),
                            masses_kg=(30.0,), grid="full", hops=12, settle_hops=3)
    cells = make_cells(config)
    assert [(c.policy, c.leg_rest_length_m, c.mass_kg) for c in cells] == [("raibert", 0.5, 30.0), ("tmm", 0.5, 30.0)]
    for cell in cells:
        row = execute_cell(cell)
        # the scaled leg written out (nominal value * 0.5 m / 0.6 m): thigh, travel, apex height, fall height
        env = gym.make("SlipHopper-v0", leg_rest_length_m=0.5, mass_kg=30.0, thigh_length_m=0.3 * 0.5 / 0.6,
                       leg_compression_max_m=0.25 * 0.5 / 0.6, apex_height_target_m=0.7 * 0.5 / 0.6,
                       fall_height_m=0.3 * 0.5 / 0.6)
        policy = make_policy(cell.policy, env)
        observation, _ = env.reset(seed=0, options={"speed_profile": ConstantProfile(7.0, 12)})
        policy.reset()
        speeds, stance, desired, sweep, termination, hops = [], [], [], [], None, 0
        while True:
            observation, _, terminated, truncated, info = env.step(policy.predict(observation)[0])
            if terminated:
                termination = info["termination"]
                break
            hops += 1
            speeds.append(info["forward_speed"])
            stance.append(info["stance_time"])
            desired.append(policy.last_decision.desired_stance_time_s)
            sweep.append(info["sweep_angle"])
            if truncated:
                break
        speeds, stance, desired = np.array(speeds), np.array(stance), np.array(desired)
        assert row["fell"] == ("1" if termination else "0")
        assert row["termination"] == (termination or "")
        assert int(row["hops_survived"]) == hops
        if hops == 0:  # a fall at the first hop: no hop to measure, every metric NaN
            assert all(math.isnan(float(row[key])) for key in ("speed_rmse_m_per_s", "stance_time_error",
                                                                 "sweep_angle_mean_rad"))
        else:
            assert float(row["speed_rmse_m_per_s"]) == pytest.approx(np.sqrt(np.mean((speeds - 7.0) ** 2)), rel=1e-12)
            assert float(row["stance_time_error"]) == pytest.approx(
                np.mean(np.abs(stance - desired) / desired), rel=1e-12)
            assert float(row["sweep_angle_mean_rad"]) == pytest.approx(np.mean(sweep), rel=1e-12)
        if hops > 3:
            assert float(row["speed_rmse_settled_m_per_s"]) == pytest.approx(
                np.sqrt(np.mean((speeds[3:] - 7.0) ** 2)), rel=1e-12)
        assert float(row["wall_time_s"]) > 0
        if cell.policy == "raibert":
            assert termination is not None and hops < 12, "Raibert's constant leg was expected to fall at 7 m/s"
        else:
            assert termination is None and hops == 12


@pytest.mark.slow
def test_report_has_a_row_per_cell_in_grid_order_and_a_heatmap_per_policy(reference: Path) -> None:
    rows = table(reference / "sweep.csv")
    assert tuple(rows[0]) == SWEEP_COLUMNS
    keys = [(r["policy"], float(r["leg_rest_length_m"]), float(r["speed_m_per_s"])) for r in rows]
    assert keys == [(p, leg, s) for p in ("raibert", "ppo-residual") for leg in (0.5, 0.6) for s in (2.0, 6.0, 10.0)]
    # Raibert's constant spring falls at 10 m/s on both legs and at 6 m/s on the short one (the apex target
    # rises with speed, and with the leg's scale).
    fell = {(float(r["leg_rest_length_m"]), float(r["speed_m_per_s"])) for r in rows
            if r["policy"] == "raibert" and r["fell"] == "1"}
    assert fell == {(0.5, 6.0), (0.5, 10.0), (0.6, 10.0)}
    assert {r["fell"] for r in rows if r["policy"] == "ppo-residual"} == {"0"}
    for policy in ("raibert", "ppo-residual"):
        image = matplotlib.image.imread(reference / f"heatmap_{policy}.png")
        assert image.ndim == 3 and image.shape[0] > 100 and image.shape[1] > 100
    summary = (reference / "summary.md").read_text()
    assert "| raibert | 6 | 3 (50%)" in summary and "| ppo-residual | 6 | 0 (0%)" in summary
    assert "L 0.5 m: 6, 10 m/s; nominal: 10 m/s" in summary
    assert is_report(reference) and not work_dir_for(reference).exists()


@pytest.mark.slow
def test_local_and_ray_backends_give_identical_rows(small: Path, reference: Path, tmp_path: Path) -> None:
    check_ray_gives_the_local_rows("sweep", small, reference, tmp_path / "ray", "sweep.csv", DETERMINISTIC_COLUMNS)


@pytest.mark.slow
def test_an_interrupted_sweep_resumes_to_the_same_csv(small: Path, reference: Path, tmp_path: Path) -> None:
    out = tmp_path / "sweep"
    check_an_interrupted_run_resumes(run_sweep, load_sweep_file(small), out, work_dir_for(out), reference / "sweep.csv",
                                     SWEEP_COLUMNS, DETERMINISTIC_COLUMNS, cells=12)


@pytest.mark.slow
def test_a_killed_sweep_resumes_to_the_same_csv(small: Path, reference: Path, tmp_path: Path) -> None:
    """SIGKILL to the sweep's whole process group mid-run, a row cut mid-write, then ``--resume``."""
    out = tmp_path / "sweep"
    journal = work_dir_for(out) / "cells.csv"
    process = subprocess.Popen(
        [sys.executable, "-m", "slip_bench.cli", "sweep", "--config", str(small), "--out", str(out), "--no-progress"],
        cwd=REPO_ROOT, start_new_session=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
    )
    try:
        deadline = time.monotonic() + 120
        while not (journal.is_file() and journal.read_text().count("\n") >= 3):  # header + 2 cells
            assert process.poll() is None and time.monotonic() < deadline, "the sweep ended before it was killed"
            time.sleep(0.05)
    finally:
        os.killpg(process.pid, signal.SIGKILL)  # the sweep and its pool workers, by the group we started
        process.wait()
    with open(journal, "a") as handle:
        handle.write("raibert,2.0,0.5,30.0,0,6,0,,6,0.1")  # the half-written row a kill mid-write leaves
    kept = CellJournal(journal).read()
    assert 2 <= len(kept) < 12 and not out.exists()
    assert main(["sweep", "--config", str(small), "--out", str(out), "--resume", "--no-progress"]) == 0
    assert (deterministic(table(out / "sweep.csv"), DETERMINISTIC_COLUMNS)
            == deterministic(table(reference / "sweep.csv"), DETERMINISTIC_COLUMNS))


@pytest.mark.slow
def test_out_rules_and_backend_flags(small: Path, reference: Path, tmp_path: Path,
                                     capsys: pytest.CaptureFixture[str]) -> None:
    before = (reference / "sweep.csv").read_text()
    assert main(["sweep", "--config", str(small), "--out", str(reference), "--no-progress"]) == 2
    assert "--force" in capsys.readouterr().err
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "notes.txt").write_text("mine")
    for extra in ([], ["--force"]):
        assert main(["sweep", "--config", str(small), "--out", str(mine), "--no-progress", *extra]) == 2
        assert "did not write" in capsys.readouterr().err
    assert [p.name for p in mine.iterdir()] == ["notes.txt"]
    assert main(["sweep", "--config", str(small), "--backend", "local", "--ray-address", "auto",
                 "--out", str(tmp_path / "x"), "--no-progress"]) == 2
    assert "--backend ray" in capsys.readouterr().err
    assert (reference / "sweep.csv").read_text() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["mine"]


@pytest.mark.parametrize(
    ("text", "fragments"),
    [
        ("sweeps:\n  hops: 3\n", ["unknown section(s) 'sweeps'", "known sections: env, policy, sweep"]),
        ("sweep:\n  speed_m_per_s: [1.0]\n", ["sweep: unknown key(s) 'speed_m_per_s'", "speeds_m_per_s"]),
        ("sweep:\n  speeds_m_per_s: [3.0, 1.0]\n", ["sweep", "speeds_m_per_s must be strictly increasing"]),
        ("sweep:\n  speeds_m_per_s: [1.0, 40.0]\n", ["speeds_m_per_s values must be in [0, 30] m/s", "40.0"]),
        ("sweep:\n  policies: [tmm, pid]\n", ["policies: unknown policy name(s) ['pid']", "known: tmm"]),
        ("sweep:\n  grid: diagonal\n", ["grid must be one of cross, full", "'diagonal'"]),
        ("sweep:\n  hops: 0\n", ["hops must be in [1, 10000]"]),
        ("sweep:\n  hops: five\n", ["sweep.hops: Input should be a valid integer, got 'five'"]),
        ("sweep:\n  scale_with_leg: [mass_kg]\n", ["scale_with_leg: ['mass_kg'] are not scalable lengths",
                                                   "thigh_length_m"]),
        ("sweep:\n  leg_rest_lengths_m: [0.3]\n  scale_with_leg: []\n",
         ["sweep.leg_rest_lengths_m: the robot with leg_rest_length_m=0.3", "no valid hopper"]),
        ("env:\n  leg_stiffnes: 3\n",
         ["env: SlipHopperEnv options: unknown option(s) 'leg_stiffnes'", "known options"]),
        ("policy:\n  kp: 1\n", ["policy: unknown key(s) 'kp'"]),
        ("sweep:\n  backend: slurm\n", ["backend must be one of local, ray"]),
    ],
)
def test_config_errors_name_the_file_and_the_key(text: str, fragments: list[str], tmp_path: Path,
                                                 capsys: pytest.CaptureFixture[str]) -> None:
    path = _write(tmp_path / "bad.yaml", text)
    assert main(["sweep", "--config", str(path), "--out", str(tmp_path / "out"), "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("slip-bench sweep: error: ") and err.count("\n") == 1, err
    assert str(path) in err, err
    for fragment in fragments:
        assert fragment in err, err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.yaml"]


def test_missing_config_and_bad_flags_are_named(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["sweep", "--config", str(tmp_path / "none.yaml"), "--out", str(tmp_path / "o")]) == 2
    assert "config file not found" in capsys.readouterr().err
    assert main(["sweep", "--workers", "0", "--out", str(tmp_path / "o")]) == 2
    assert "command line: workers must be >= 1, got 0" in capsys.readouterr().err


def test_heatmap_grid_and_fall_list_from_hand_made_rows() -> None:
    """A cross grid: the leg panel is the slice at the nominal 30 kg, the mass panel the one at 0.6 m."""
    config = with_overrides(load_sweep_file(None), policies=("tmm",), speeds_m_per_s=(2.0, 8.0),
                            leg_rest_lengths_m=(0.5, 0.6), masses_kg=(30.0, 60.0), hops=10)

    def row(speed: float, leg: float, mass: float, survived: int) -> dict[str, str]:
        return {"policy": "tmm", "speed_m_per_s": repr(speed), "leg_rest_length_m": repr(leg),
                "mass_kg": repr(mass), "hops_survived": str(survived), "fell": "1" if survived < 10 else "0"}

    rows = [row(2.0, 0.5, 30.0, 10), row(8.0, 0.5, 30.0, 4), row(2.0, 0.6, 30.0, 10), row(8.0, 0.6, 30.0, 10),
            row(2.0, 0.6, 60.0, 10), row(8.0, 0.6, 60.0, 1)]
    leg, leg_note = heatmap_grid(rows, "tmm", "leg", config)
    np.testing.assert_array_equal(leg, [[10, 4], [10, 10]])
    assert leg_note == "at body mass 30 kg"
    mass, mass_note = heatmap_grid(rows, "tmm", "mass", config)
    np.testing.assert_array_equal(mass, [[10, 10], [10, 1]])
    assert mass_note == "at leg rest length 0.6 m"
    assert where_it_falls(rows, "tmm", config) == "L 0.5 m: 8 m/s; m 60 kg: 8 m/s"
    # a full grid without the nominal mass: the leg panel is the mean over the masses listed
    full = with_overrides(config, grid="full", masses_kg=(45.0, 60.0))
    rows = [row(2.0, 0.5, 45.0, 10), row(2.0, 0.5, 60.0, 4)]
    grid, note = heatmap_grid(rows, "tmm", "leg", full)
    assert grid[0, 0] == 7.0 and math.isnan(grid[0, 1]) and note == "mean over body mass"


def test_journal_drops_a_row_cut_mid_write_and_appends_after_it(tmp_path: Path) -> None:
    journal = CellJournal(tmp_path / "cells.csv")
    first = {name: str(i) for i, name in enumerate(SWEEP_COLUMNS)}
    journal.append(first)
    with open(journal.path, "a") as handle:
        handle.write("tmm,1.0,0.6")  # a kill in the middle of a write
    assert journal.read() == [first]
    second = dict(first, fingerprint="f2")
    journal.append(second)
    assert journal.read() == [first, second]
    assert journal.path.read_text().count("\n") == 3


def test_command_line_overrides_use_the_files_sections(configs_dir: Path) -> None:
    config = load_sweep_file(configs_dir / "sweep.yaml", {
        "sweep.hops": 8, "sweep.settle_hops": 2, "policy.kp_m_per_m_per_s": 0.1, "env.friction_coefficient": 0.9,
    })
    assert config.sweep.hops == 8 and config.gains.kp_m_per_m_per_s == 0.1
    assert config.env_overrides["friction_coefficient"] == 0.9
    with pytest.raises(ConfigError, match=r"command line: sweep: unknown key\(s\) 'hop'"):
        load_sweep_file(configs_dir / "sweep.yaml", {"sweep.hop": 5})
    with pytest.raises(ConfigError, match=r"command line: unknown section\(s\) 'swep.hops'"):
        load_sweep_file(configs_dir / "sweep.yaml", {"swep.hops": 5})
    with pytest.raises(ConfigError, match="hops must be in"):
        load_sweep_file(configs_dir / "sweep.yaml", {"sweep.hops": 0})


@pytest.mark.slow
def test_a_grown_grid_reuses_the_cells_it_shares_with_the_previous_report(small: Path, reference: Path,
                                                                          tmp_path: Path) -> None:
    import shutil

    out = tmp_path / "sweep"
    shutil.copytree(reference, out)
    grown = _write(tmp_path / "grown.yaml", SMALL.replace("[2.0, 6.0, 10.0]", "[2.0, 4.0, 6.0, 10.0]"))
    outcome = run_sweep(load_sweep_file(grown), out, resume=True, force=True, progress=False)
    assert (outcome.reused, outcome.computed) == (12, 4)  # 2 policies x 2 legs at the new 4 m/s
    before = {row["fingerprint"]: row for row in table(reference / "sweep.csv")}
    rows = table(out / "sweep.csv")
    assert [row["speed_m_per_s"] for row in rows].count("4.0") == 4 and len(rows) == 16
    for row in rows:  # the shared cells are the previous report's rows, wall times included: not run again
        if row["speed_m_per_s"] != "4.0":
            assert row == before[row["fingerprint"]]
    # The new cells are what a sweep of them alone measures.
    only_new = _write(tmp_path / "new.yaml", SMALL.replace("[2.0, 6.0, 10.0]", "[4.0]"))
    run_sweep(load_sweep_file(only_new), tmp_path / "fresh", progress=False)
    assert deterministic([row for row in rows if row["speed_m_per_s"] == "4.0"], DETERMINISTIC_COLUMNS) == \
        deterministic(table(tmp_path / "fresh" / "sweep.csv"), DETERMINISTIC_COLUMNS)
