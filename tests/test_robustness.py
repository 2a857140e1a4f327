"""``slip-bench robustness``: config checks, the statistics against hand calculations, identical rows on the
local and Ray backends, an interrupted run that resumes to the same CSV, and the report folder's rules."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import matplotlib.image
import pytest
from grid_job_checks import check_an_interrupted_run_resumes, check_ray_gives_the_local_rows, table

from evaluation.robustness.robustness import FULL_CONFIG, run_robustness, work_dir_for
from evaluation.robustness.robustness_cells import (
    DETERMINISTIC_COLUMNS,
    ROBUSTNESS_COLUMNS,
    disturbance_kwargs,
    execute_cell,
    make_cells,
)
from evaluation.robustness.robustness_config import (
    DEFAULT_MIXES,
    SCRIPTED_GROUND,
    load_robustness_file,
    scripted_ground,
)
from evaluation.robustness.robustness_report import per_speed_tables
from evaluation.robustness.robustness_stats import (
    curve,
    hops_to_fall,
    largest_survived,
    mcnemar_exact,
    paired_test,
    summary,
    wilson_interval,
)
from evaluation.shared.grid_cell import measure_cell
from slip_bench.cli import main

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
    # 2 of 8 by the formula: (p + z^2/2n -+ z sqrt(p(1-p)/n + z^2/4n^2)) / (1 + z^2/n).
    p, n = 0.25, 8
    centre, half = p + z2 / (2 * n), z2**0.5 * (p * (1 - p) / n + z2 / (4 * n * n)) ** 0.5
    assert wilson_interval(2, 8) == pytest.approx(((centre - half) / (1 + z2 / n), (centre + half) / (1 + z2 / n)))
    with pytest.raises(ValueError, match="falls=5, runs=4"):
        wilson_interval(5, 4)


def test_mcnemar_exact_against_the_hand_worked_binomial() -> None:
    # b = 8, c = 1: two-sided exact p = 2 * P(X <= 1 | n = 9, 1/2) = 2 * (1 + 9) / 2^9 = 0.0390625.
    assert mcnemar_exact(8, 1) == pytest.approx(0.0390625, abs=1e-12)
    assert mcnemar_exact(1, 8) == pytest.approx(0.0390625, abs=1e-12)
    assert mcnemar_exact(3, 3) == pytest.approx(1.0)
    assert mcnemar_exact(0, 0) == 1.0  # no discordant pair: nothing tells them apart
    with pytest.raises(ValueError, match="b=-1"):
        mcnemar_exact(-1, 2)


def _fall_row(policy: str, seed: int, fell: bool, hops_survived: int = 5, speed: float = 6.0,
              disturbance: str = "terrain_step_std_m", magnitude: float = 0.02) -> dict:
    return {"policy": policy, "disturbance": disturbance, "magnitude": repr(magnitude), "speed_m_per_s": repr(speed),
            "seed": str(seed), "fell": "1" if fell else "0", "hops_survived": str(hops_survived),
            "speed_rmse_settled_m_per_s": "0.1", "termination": "fell" if fell else ""}


def test_paired_test_counts_the_discordant_pairs_on_shared_seeds() -> None:
    # Seeds 0-9: hmm falls on 0-7, tmm on 8 only; seed 9 both held; seed 10 is hmm's alone (no pair).
    hmm = [_fall_row("hmm", s, s < 8) for s in range(11)]
    tmm = [_fall_row("tmm", s, s == 8) for s in range(10)]
    test = paired_test(hmm, tmm)
    assert (test["pairs"], test["b"], test["c"]) == (10, 8, 1)
    assert test["p"] == pytest.approx(0.0390625)
    # Another speed's seed 0 is another pair: the run of tmm at 9 m/s does not pair with hmm's at 6 m/s.
    assert paired_test([_fall_row("hmm", 0, True)], [_fall_row("tmm", 0, False, speed=9.0)])["pairs"] == 0


def test_hops_to_fall_is_the_median_over_the_runs_that_fell() -> None:
    rows = [_fall_row("tmm", 0, True, 3), _fall_row("tmm", 1, True, 10), _fall_row("tmm", 2, False, 30),
            _fall_row("tmm", 3, True, 6), _fall_row("tmm", 4, True, 7)]
    assert hops_to_fall(rows) == {"falls": 4, "median_hop": 6.5}
    empty = hops_to_fall([_fall_row("tmm", 0, False, 30)])
    assert empty["falls"] == 0 and empty["median_hop"] != empty["median_hop"]  # NaN


def test_per_speed_tables_from_hand_made_rows(tmp_path: Path) -> None:
    path = tmp_path / "two_speeds.yaml"
    path.write_text(SMALL.replace("speeds_m_per_s: [6.0]", "speeds_m_per_s: [6.0, 9.0]"))
    config = load_robustness_file(path)
    rows = []
    for speed in (6.0, 9.0):
        for seed in (0, 1):
            rows += [_fall_row(p, seed, False, 4, speed, "none", 0.0) for p in ("tmm", "hmm")]
    # Ground std 2 cm: at 6 m/s hmm falls on both seeds (hops 1 and 3) where tmm holds; at 9 m/s both fall on seed 0.
    rows += [_fall_row("tmm", s, False, 4, 6.0) for s in (0, 1)] + [_fall_row("hmm", 0, True, 1, 6.0),
                                                                    _fall_row("hmm", 1, True, 3, 6.0)]
    rows += [_fall_row(p, 0, True, 2, 9.0) for p in ("tmm", "hmm")] + [_fall_row(p, 1, False, 4, 9.0)
                                                                       for p in ("tmm", "hmm")]
    text = per_speed_tables(summary(rows, config), config)
    section = text.split("## ground height std 2 cm")[1].split("##")[0]
    lines = [line for line in section.splitlines() if line.startswith("| ") and not line.startswith("| speed")]
    assert lines == [
        "| 6 | tmm | 0 / 2 | 0% [0%, 66%] | (baseline) | - |",
        "| 6 | hmm | 2 / 2 | 100% [34%, 100%] | 0.5 (2 / 0) | 2 (2) |",
        "| 9 | tmm | 1 / 2 | 50% [9%, 91%] | (baseline) | 2 (1) |",
        "| 9 | hmm | 1 / 2 | 50% [9%, 91%] | 1 (0 / 0) | 2 (1) |",
    ]
    assert all(line.count("|") - 1 <= 9 for line in text.splitlines() if line.startswith("|"))
    pooled = summary(rows, config)["disturbances"]["terrain_step_std_m"]["curves"]["hmm"][1]
    assert (pooled["runs"], pooled["falls"], pooled["mcnemar"]["b"], pooled["hops_to_fall"]["median_hop"]) == (
        4, 3, 2, 2.0)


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


def test_every_policy_at_a_point_runs_the_same_seeds_and_disturbances(small: Path) -> None:
    """Paired runs: per (disturbance, magnitude, speed) each row policy has the same seeds and disturbance keywords."""
    cells = make_cells(load_robustness_file(small))
    by_policy: dict[str, set] = {}
    for cell in cells:
        by_policy.setdefault(cell.row_policy, set()).add(
            (cell.disturbance, cell.magnitude, cell.speed_m_per_s, cell.seed, cell.env_kwargs, cell.ground_heights_m))
    assert by_policy["tmm"] == by_policy["hmm"] and len(by_policy["tmm"]) == CELLS // 2


def test_the_disturbance_draws_do_not_depend_on_the_policy(small: Path) -> None:
    """Hop k of seed s meets the same ground and spring error under every policy (the env's own draws)."""
    import gymnasium as gym

    class Record(gym.Wrapper):
        def __init__(self, env: gym.Env, into: list) -> None:
            super().__init__(env)
            self.into = into

        def step(self, action):  # noqa: ANN001, ANN202
            result = self.env.step(action)
            info = result[4]
            self.into.append((info["ground_height_m"], info["realised_stiffness"] / info["stiffness"]))
            return result

    cells = [cell for cell in make_cells(load_robustness_file(small))
             if cell.disturbance == "terrain_step_std_m" and cell.seed == 0]
    draws = {}
    for cell in cells:
        kwargs = (*cell.env_kwargs, ("stiffness_error_std", 0.2))
        seen: list = []
        measure_cell(dataclasses.replace(cell, hops=3, env_kwargs=kwargs), wrap=lambda env, s=seen: Record(env, s))
        draws[cell.policy] = seen
    assert set(draws) == {"tmm", "hmm"}
    n = min(len(d) for d in draws.values())
    assert n >= 2 and draws["tmm"][:n] == draws["hmm"][:n]
    assert len({ground for ground, _ in draws["tmm"]}) == len(draws["tmm"])  # the ground does vary


def test_a_reference_policy_runs_with_its_env_keywords(tmp_path: Path) -> None:
    path = tmp_path / "reference.yaml"
    path.write_text(SMALL + "  reference_policies:\n    tmm-tight: {policy: tmm, env: {traction_margin_rad: 0.1}}\n")
    config = load_robustness_file(path)
    assert config.robustness.row_policies == ("tmm", "hmm", "tmm-tight")
    cells = make_cells(config)
    tight = [cell for cell in cells if cell.row_policy == "tmm-tight"]
    plain = [cell for cell in cells if cell.row_policy == "tmm"]
    assert len(tight) == len(plain) and {cell.policy for cell in tight} == {"tmm"}
    assert all(dict(cell.env_kwargs)["traction_margin_rad"] == 0.1 for cell in tight)
    assert all("traction_margin_rad" not in dict(cell.env_kwargs) for cell in plain)
    assert not {cell.fingerprint for cell in tight} & {cell.fingerprint for cell in plain}
    # The keyword reaches the env the policy hops on, and the row carries the reference's name.
    cell = next(c for c in tight if c.disturbance == "none")
    cell = dataclasses.replace(cell, hops=2)
    seen = []
    measure_cell(cell, wrap=lambda env: seen.append(env.unwrapped.config.controller.traction_margin_rad) or env)
    assert seen == [0.1]
    assert execute_cell(cell)["policy"] == "tmm-tight"


def test_a_mix_is_one_family_that_sets_all_its_keywords(tmp_path: Path) -> None:
    path = tmp_path / "mix.yaml"
    path.write_text(SMALL.replace("  mixes: {}\n", "") .replace("policies: [tmm, hmm]", "policies: [tmm]"))
    config = load_robustness_file(path)
    assert dict(config.robustness.families())["field-mild"] == (1.0,)
    mild = DEFAULT_MIXES["field-mild"]
    assert disturbance_kwargs(config, "field-mild", 1.0) == mild
    cells = [cell for cell in make_cells(config) if cell.disturbance == "field-harsh"]
    assert len(cells) == 2 and {cell.magnitude for cell in cells} == {1.0}
    seen = []
    measure_cell(dataclasses.replace(cells[0], hops=2), wrap=lambda env: seen.append(env.unwrapped.config) or env)
    assert mild == {"field_preset": "field-mild"}
    # The env's preset, every one of its keywords at once (slip_env.disturbances.FIELD_PRESETS, by hand).
    harsh = {"terrain_step_std_m": 0.04, "observation_noise_std": 0.05, "stiffness_error_std": 0.2,
             "touchdown_angle_error_std_deg": 2.0, "push_impulse_n_s": 40.0, "push_probability": 0.3}
    assert {key: getattr(seen[0].disturbances, key) for key in harsh} == harsh
    assert seen[0].disturbances.terrain_model == "independent"


def test_the_full_preset_has_200_paired_runs_per_verdict_point() -> None:
    config = load_robustness_file(FULL_CONFIG)
    grid = config.robustness
    assert grid.seeds >= 200 and grid.first_seed >= 350  # disjoint from the development seeds 300-349
    assert {13.0, 15.0} <= set(grid.speeds_m_per_s)
    assert dict(grid.families()) == {
        "terrain_step_std_m": (0.02, 0.04), "random_walk_std_m": (0.02,), "field-mild": (1.0,)
    }
    assert set(grid.reference_policies) == {"tmm-sighted", "tmm-energy-law"}


def test_full_and_config_are_one_or_the_other(small: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["robustness", "--full", "--config", str(small), "--out", str(tmp_path / "r"), "--no-progress"]) == 2
    assert f"give one of --full and --config {small}" in capsys.readouterr().err
    assert not (tmp_path / "r").exists()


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
        ("robustness:\n  reference_policies: {x: {policy: tmm, bogus: 1}}\n", "bogus"),
        ("robustness:\n  reference_policies: {x: {policy: tmmm}}\n", "unknown policy name"),
        ("robustness:\n  reference_policies: {hmm: {policy: tmm}}\n", "'hmm' is already a name in policies"),
        ("robustness:\n  reference_policies: {x: {policy: tmm, env: {ground_previe: true}}}\n", "ground_previe"),
        ("robustness:\n  mixes: {m: {not_a_keyword: 1.0}}\n", "not_a_keyword"),
        ("robustness:\n  mixes: {stairs_m: {terrain_step_std_m: 0.02}}\n", "a disturbance's own name"),
        ("robustness:\n  mixes: {m: {max_hops: 50}}\n", "turns no disturbance on"),
    ],
)
def test_config_errors_name_the_key(text: str, fragment: str, tmp_path: Path) -> None:
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    with pytest.raises(ValueError, match=None) as error:  # a ConfigError is a ValueError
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
    assert "McNemar p vs tmm" in text and "wall time" in text and summary["wall_time_s"] > 0
    per_speed = (reference / "per_speed.md").read_text()
    assert "## ground height std 2 cm" in per_speed and "| 6 | hmm |" in per_speed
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
