"""``slip-bench robustness``: config checks, the statistics against hand calculations, identical rows on the
local and Ray backends, an interrupted run that resumes to the same CSV, and the report folder's rules."""

from __future__ import annotations

import json
from pathlib import Path

import matplotlib.image
import pytest
from grid_job_checks import check_an_interrupted_run_resumes, check_ray_gives_the_local_rows, table

from evaluation.robustness.robustness import run_robustness, work_dir_for
from evaluation.robustness.robustness_cells import DETERMINISTIC_COLUMNS, ROBUSTNESS_COLUMNS, make_cells
from evaluation.robustness.robustness_config import SCRIPTED_GROUND, load_robustness_file, scripted_ground
from evaluation.robustness.robustness_stats import curve, largest_survived, wilson_interval
from slip_bench.cli import main
from slip_common.config import ConfigError

#: 2 policies x 1 speed x (2 seeds x (undisturbed + 3 disturbed points) of 4 hops + 1 seed x one curb of 6 hops)
#: = 18 cells.
SMALL = """\
robustness:
  policies: [tmm, hmm]
  speeds_m_per_s: [6.0]
  magnitudes:
    terrain_step_std_m: [0.02]
    push_impulse_n_s: [30.0]
    observation_noise_std: []
    stiffness_error_std: [0.2]
    random_walk_std_m: []
    curb_down_m: [0.04]
    curb_up_m: []
    stairs_m: []
  push_probability: 1.0
  seeds: 2
  hops: 4
  settle_hops: 1
  scripted_seeds: 1
  scripted_hops: 6
  scripted_step_hop: 2
  workers: 2
  mixes: {}
"""
CELLS = 18


@pytest.fixture(scope="module")
def small(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("config") / "small.yaml"
    path.write_text(SMALL)
    return path


@pytest.fixture(scope="module")
def reference(small: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The small benchmark, uninterrupted, on the local backend (2 processes): its report folder."""
    out = tmp_path_factory.mktemp("reference") / "robustness"
    assert main(["robustness", "--config", str(small), "--out", str(out), "--no-progress"]) == 0
    return out


# --- statistics -------------------------------------------------------------------------------
def test_wilson_interval_matches_the_hand_calculation() -> None:
    z2 = 1.959963984540054**2
    # 0 of n: (0, z^2 / (n + z^2)); n of n: its mirror; 5 of 10: the textbook (0.2366, 0.7634).
    assert wilson_interval(0, 4) == pytest.approx((0.0, z2 / (4 + z2)), abs=1e-12)
    assert wilson_interval(4, 4) == pytest.approx((4 / (4 + z2), 1.0), abs=1e-12)
    assert wilson_interval(5, 10) == pytest.approx((0.2366, 0.7634), abs=1e-4)
    assert wilson_interval(0, 0) == (0.0, 1.0)


def _row(policy: str, disturbance: str, magnitude: float, seed: int, fell: bool, rmse: float = 0.1) -> dict:
    return {"policy": policy, "disturbance": disturbance, "magnitude": repr(magnitude), "speed_m_per_s": "6.0",
            "seed": str(seed), "fell": "1" if fell else "0", "speed_rmse_settled_m_per_s": repr(rmse)}


def test_curves_and_the_largest_magnitude_held_from_hand_made_rows(small: Path) -> None:
    config = load_robustness_file(small)
    rows = [_row("tmm", "none", 0.0, s, False, 0.1) for s in (0, 1)]
    rows += [_row("tmm", "terrain_step_std_m", 0.02, 0, False, 0.3), _row("tmm", "terrain_step_std_m", 0.02, 1, True)]
    rows += [_row("tmm", "push_impulse_n_s", 30.0, s, False) for s in (0, 1)]
    rows += [_row("hmm", "none", 0.0, 0, True), _row("hmm", "none", 0.0, 1, False)]
    points = curve(rows, config, "tmm", "terrain_step_std_m")
    assert [(p["magnitude"], p["runs"], p["falls"]) for p in points] == [(0.0, 2, 0), (0.02, 2, 1)]
    assert points[1]["settled_speed_rmse_held_m_per_s"] == pytest.approx(0.3)  # the held run only
    assert points[1]["fall_rate_ci95"] == pytest.approx(list(wilson_interval(1, 2)))
    assert largest_survived(rows, config, "tmm", "terrain_step_std_m", 6.0) == 0.0
    assert largest_survived(rows, config, "tmm", "push_impulse_n_s", 6.0) == 30.0
    assert largest_survived(rows, config, "hmm", "push_impulse_n_s", 6.0) is None  # fell undisturbed


# --- config -----------------------------------------------------------------------------------
def test_the_shipped_config_gives_a_grid_of_distinct_cells() -> None:
    config = load_robustness_file(Path(__file__).resolve().parent.parent / "configs" / "robustness.yaml")
    cells = make_cells(config)
    grid = config.robustness
    scripted = sum(len(values) for name, values in grid.magnitudes.swept() if name in SCRIPTED_GROUND)
    random = 1 + sum(len(values) for name, values in grid.families() if name not in SCRIPTED_GROUND)
    per_policy_speed = random * grid.seeds + scripted * grid.scripted_seeds
    assert len(cells) == len(grid.row_policies) * len(grid.speeds_m_per_s) * per_policy_speed
    assert len({cell.fingerprint for cell in cells}) == len(cells)
    curbs = [cell for cell in cells if cell.disturbance == "curb_down_m" and cell.magnitude == 0.09]
    assert {cell.ground_heights_m for cell in curbs} == {(0.0,) * grid.scripted_step_hop + (-0.09,)}
    assert {cell.hops for cell in curbs} == {grid.scripted_hops}
    walks = [cell for cell in cells if cell.disturbance == "random_walk_std_m"]
    assert walks and all(dict(cell.env_kwargs)["terrain_model"] == "random_walk" for cell in walks)


def test_the_staircase_goes_up_five_steps_and_back_down() -> None:
    rise = 0.03
    heights = scripted_ground("stairs_m", rise, 2)
    assert heights == pytest.approx([0.0, 0.0, 0.03, 0.06, 0.09, 0.12, 0.15, 0.12, 0.09, 0.06, 0.03, 0.0])
    assert scripted_ground("curb_up_m", 0.06, 3) == (0.0, 0.0, 0.0, 0.06)
    assert scripted_ground("terrain_step_std_m", 0.02, 3) is None


@pytest.mark.parametrize(
    ("text", "fragment"),
    [
        ("robustness:\n  magnitudes:\n    push_impulse_n_s: [30.0, 15.0]\n", "strictly increasing"),
        ("robustness:\n  magnitudes:\n    terrain_step_std_m: [-0.01]\n", "terrain_step_std_m values must be in"),
        ("robustness:\n  magnitudes:\n    stiffness_error_std: [0.5]\n", "stiffness_error_std values must be in"),
        ("robustness:\n  push_probability: 1.5\n", "push_probability must be in (0, 1]"),
        ("robustness:\n  policies: [tmmm]\n", "unknown policy name"),
        ("robustness:\n  seedz: 3\n", "seedz"),
        ("env:\n  push_impulse_n_s: 10.0\n  push_probability: 1.0\n", "must leave them off"),
        ("env:\n  terrain_step_std_m: -1.0\n", "terrain_step_std_m must be in"),
        ("robustnes: {}\n", "robustnes"),
    ],
)
def test_config_errors_name_the_key(text: str, fragment: str, tmp_path: Path) -> None:
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    with pytest.raises(ConfigError, match=None) as error:
        load_robustness_file(path)
    assert fragment in str(error.value) and str(path) in str(error.value)


# --- the job ----------------------------------------------------------------------------------
@pytest.mark.slow
def test_report_has_a_row_per_cell_tables_json_and_a_figure(small: Path, reference: Path) -> None:
    rows = table(reference / "robustness.csv")
    config = load_robustness_file(small)
    assert [row["fingerprint"] for row in rows] == [cell.fingerprint for cell in make_cells(config)]
    assert tuple(rows[0]) == ROBUSTNESS_COLUMNS and len(rows) == CELLS
    # Pushes happen only in the push cells (probability 1 there: at most one per hop).
    for row in rows:
        pushes = int(row["pushes_applied"])
        if row["disturbance"] == "push_impulse_n_s":
            assert 1 <= pushes <= int(row["hops_survived"]) + int(row["fell"])
        else:
            assert pushes == 0
    summary = json.loads((reference / "summary.json").read_text())
    assert set(summary["disturbances"]) == {"terrain_step_std_m", "push_impulse_n_s", "stiffness_error_std",
                                            "curb_down_m"}
    curb_rows = [r for r in rows if r["disturbance"] == "curb_down_m"]
    assert len(curb_rows) == 2 and {r["hops"] for r in curb_rows} == {"6"}
    for policy, causes in summary["disturbances"]["curb_down_m"]["fall_causes"].items():
        fell = [r["termination"] for r in curb_rows if r["policy"] == policy and r["fell"] == "1"]
        assert causes == {cause: fell.count(cause) for cause in set(fell)}
    terrain = summary["disturbances"]["terrain_step_std_m"]["curves"]["tmm"]
    measured = [r for r in rows if r["policy"] == "tmm" and r["disturbance"] == "terrain_step_std_m"]
    assert terrain[1]["falls"] == sum(r["fell"] == "1" for r in measured) and terrain[1]["runs"] == 2
    text = (reference / "summary.md").read_text()
    assert "## Verdict" in text and "Wilson" in text and "Largest ground height std survived" in text
    assert "Largest curb down survived" in text and "Falls by cause" in text
    glance = [line for line in text.splitlines() if line.startswith("| ground height std 2 cm |")]
    assert glance == ["| ground height std 2 cm | " + " | ".join(
        f"{terrain_policy[1]['falls']} of 2" for terrain_policy in
        (summary["disturbances"]["terrain_step_std_m"]["curves"][p] for p in ("tmm", "hmm"))) + " |"]
    assert matplotlib.image.imread(reference / "fall_rate.png").shape[2] in (3, 4)
    assert (reference / ".slip-bench-report").is_file() and not work_dir_for(reference).exists()


@pytest.mark.slow
def test_local_and_ray_backends_give_identical_rows(small: Path, reference: Path, tmp_path: Path) -> None:
    check_ray_gives_the_local_rows("robustness", small, reference, tmp_path / "ray", "robustness.csv",
                                   DETERMINISTIC_COLUMNS)


@pytest.mark.slow
def test_an_interrupted_run_resumes_to_the_same_csv(small: Path, reference: Path, tmp_path: Path) -> None:
    out = tmp_path / "robustness"
    check_an_interrupted_run_resumes(run_robustness, load_robustness_file(small), out, work_dir_for(out),
                                     reference / "robustness.csv", ROBUSTNESS_COLUMNS, DETERMINISTIC_COLUMNS, CELLS)


@pytest.mark.slow
def test_out_rules(small: Path, reference: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    user = tmp_path / "mine"
    user.mkdir()
    (user / "notes.txt").write_text("mine")
    assert main(["robustness", "--config", str(small), "--out", str(user), "--no-progress"]) == 2
    # The error (on stderr) names the folder and refuses it; it never offers --force, which would not help.
    err = capsys.readouterr().err
    assert (user / "notes.txt").read_text() == "mine"
    assert f"--out {user} holds files slip-bench did not write; refusing" in err and "pass --force" not in err
    assert main(["robustness", "--config", str(small), "--out", str(user), "--force", "--no-progress"]) == 2
    assert (user / "notes.txt").is_file()  # a user's folder is never replaced
    assert "did not write; refusing" in capsys.readouterr().err
    # A previous report is replaced only with --force; --resume --force reuses all of its cells.
    assert main(["robustness", "--config", str(small), "--out", str(reference), "--no-progress"]) == 2
    assert f"--out {reference} holds a previous slip-bench report; pass --force" in capsys.readouterr().err
    config = load_robustness_file(small)
    outcome = run_robustness(config, reference, resume=True, force=True, progress=False)
    assert (outcome.reused, outcome.computed) == (CELLS, 0)
