"""The robust track of ``slip-bench rl-benchmark``: its statistics against hand calculations, the held-out split
checks, paired runs that meet the same disturbances whatever the policy, and ``--robust --quick`` end to end,
interrupted and resumed to exactly the rows of an uninterrupted run."""

from __future__ import annotations

import json
import math
import shutil
from pathlib import Path

import numpy as np
import pytest

from evaluation.rl_benchmark.robust_config import load_robust_track
from evaluation.rl_benchmark.robust_summary import fall_stats, paired_mcnemar
from slip_common.config import ConfigError


def _row(condition: str, speed: float, seed: int, fell: bool, hops: int = 30, rmse: float = 0.1) -> dict:
    return {"condition": condition, "speed_m_per_s": repr(speed), "seed": str(seed), "fell": "1" if fell else "0",
            "hops_survived": str(hops), "speed_rmse_settled_m_per_s": repr(rmse), "model_seed": "-1"}


def test_the_fall_rate_interval_and_paired_test_are_the_hand_calculations() -> None:
    # Wilson score interval of 13 falls in 50 runs, by its formula.
    rows = [_row("c", 10.0, s, s < 13, hops=s if s < 13 else 30, rmse=0.1 + 0.01 * s) for s in range(50)]
    stats = fall_stats(rows)
    n, p, z = 50, 13 / 50, 1.959963984540054
    centre, half = (p + z * z / (2 * n)) / (1 + z * z / n), z / (1 + z * z / n) * math.sqrt(
        p * (1 - p) / n + z * z / (4 * n * n))
    assert stats["fall_rate"] == p
    assert stats["fall_rate_ci95"] == pytest.approx([centre - half, centre + half], abs=1e-12)
    assert stats["median_hop_of_fall"] == 6.0  # falls at hops 0..12
    assert stats["settled_speed_rmse_held_m_per_s"] == pytest.approx(np.mean([0.1 + 0.01 * s for s in range(13, 50)]))
    # McNemar, exact: b = 7 runs where the policy fell and TMM held, c = 1 the reverse, 42 concordant pairs.
    baseline = [_row("c", 10.0, s, s in (0, 20)) for s in range(50)]
    mine = [_row("c", 10.0, s, s in (0, *range(1, 8))) for s in range(50)]
    test = paired_mcnemar(mine, baseline)
    assert (test["pairs"], test["b"], test["c"]) == (50, 7, 1)
    assert test["p"] == pytest.approx(2 * (1 + 8) / 2**8)  # 2 P(X <= 1), X ~ Binomial(8, 1/2)
    # Runs pair by condition, speed and seed only: another speed's run is no pair.
    assert paired_mcnemar([_row("c", 12.0, 0, True)], baseline)["pairs"] == 0


def _write(folder: Path, track: str, learner_extra: str = "") -> Path:
    (folder / "robust.yaml").write_text(track)
    shipped = (Path(__file__).resolve().parent.parent / "configs" / "ppo_robust.yaml").read_text()
    (folder / "ppo_robust.yaml").write_text(shipped + learner_extra)
    return folder / "robust.yaml"


TRACK = "robust_track:\n  learners: {learner: ppo_robust.yaml}\n"


@pytest.mark.parametrize(("track", "extra", "match"), [
    (TRACK + "  first_test_seed: 1001\n", "", r"training seeds \[1001, 1002"),
    (TRACK, "", None),
    (TRACK + "  families: {terrain_step_std_m: [0.02, 0.03], stairs_m: [0.03]}\n", "",
     r"terrain_step_std_m: its top magnitude 0.03 is below learner learner's training range top 0.04"),
    (TRACK + "  held_out_family: curb\n", "", r"randomization.curb_m trains on the held-out family 'curb'"),
    (TRACK + "  families: {terrain_step_std_m: [0.08]}\n", "", r"must test the held-out family 'stairs'"),
    (TRACK + "  mix_seeds: .nan\n", "", "mix_seeds"),
    (TRACK + "  families: {stairs: [0.03]}\n", "", r"unknown name\(s\) \['stairs'\]"),
    (TRACK + "  policies: [hmm]\n", "", "policies must hold tmm"),
    ("robust_track:\n  learners: {tmm: ppo_robust.yaml}\n", "", r"share the row name\(s\) \['tmm'\]"),
])
def test_the_held_out_split_and_bad_keys_are_checked_by_name(tmp_path: Path, track: str, extra: str,
                                                              match: str | None) -> None:
    path = _write(tmp_path, track, extra)
    if match is None:
        config = load_robust_track(path)
        assert config.learner_configs["learner"].randomization.stairs_m == ()
        return
    with pytest.raises(ConfigError, match=match):
        load_robust_track(path)


def test_a_learner_that_trains_on_the_held_out_family_is_refused(tmp_path: Path) -> None:
    text = (Path(__file__).resolve().parent.parent / "configs" / "ppo_robust.yaml").read_text()
    (tmp_path / "ppo_robust.yaml").write_text(text.replace("  stairs_m: []", "  stairs_m: [0.0, 0.02]"))
    (tmp_path / "robust.yaml").write_text(TRACK)
    with pytest.raises(ConfigError, match=r"randomization.stairs_m trains on the held-out family 'stairs'"):
        load_robust_track(tmp_path / "robust.yaml")


def test_the_shipped_configs_hold_the_test_out_of_training(configs_dir: Path) -> None:
    from evaluation.rl_benchmark.robust_cells import conditions

    for quick in (False, True):
        config = load_robust_track(configs_dir / "rl_benchmark_robust.yaml", quick=quick)
        assert set(config.learner_configs) == {"ppo-residual-robust", "ppo-scratch-robust"}
        assert {c.learner.name for c in config.learner_configs.values()} == {"ppo-residual", "ppo-scratch"}
    config = load_robust_track(configs_dir / "rl_benchmark_robust.yaml")
    runs = {}
    for condition in conditions(config.track):
        if condition.top:
            runs[condition.name] = len(condition.speeds_m_per_s) * len(condition.seeds)
    assert min(runs.values()) >= 200 and len(runs) == 4 + 8  # the mixes' bands and every family's top


class _Recorder:
    """Wraps the env the episode loop steps, recording each hop's policy-independent disturbance draws."""

    def __init__(self, sink: list) -> None:
        self.sink = sink

    def __call__(self, env):
        import gymnasium as gym

        sink = self.sink

        class Record(gym.Wrapper):
            def step(self, action):
                result = self.env.step(action)
                info = result[4]
                sink.append((info["realised_stiffness"] / info["stiffness"], info["touchdown_angle_error_rad"]))
                return result

        return Record(env)


@pytest.mark.slow
def test_paired_runs_meet_the_same_disturbances_whatever_the_policy(configs_dir: Path) -> None:
    from evaluation.rl_benchmark.robust_cells import RowPolicy, make_cells
    from evaluation.shared.grid_cell import measure_cell

    config = load_robust_track(configs_dir / "rl_benchmark_robust.yaml", quick=True)
    cells = make_cells(config, [RowPolicy("tmm", "tmm"), RowPolicy("hmm", "hmm")])
    harsh = [c for c in cells if c.condition == "field-harsh 3-9 m/s"]
    by_row = {row: [c for c in harsh if c.row == row] for row in ("tmm", "hmm")}
    assert [(c.speed_m_per_s, c.seed) for c in by_row["tmm"]] == [(c.speed_m_per_s, c.seed) for c in by_row["hmm"]]
    per_seed = []
    for tmm_cell, hmm_cell in zip(by_row["tmm"], by_row["hmm"], strict=True):
        draws = {}
        for row, cell in (("tmm", tmm_cell), ("hmm", hmm_cell)):
            draws[row] = []
            measure_cell(cell, wrap=_Recorder(draws[row]))
        common = min(len(draws["tmm"]), len(draws["hmm"]))
        assert common >= 3
        # The spring error's factor (realised / commanded spring: the same draw, up to the rounding of each
        # policy's own command) and the aim's offset (the draw itself) hop by hop.
        for (tmm_factor, tmm_angle), (hmm_factor, hmm_angle) in zip(draws["tmm"][:common], draws["hmm"][:common],
                                                                     strict=True):
            assert tmm_factor == pytest.approx(hmm_factor, rel=1e-12) and tmm_angle == hmm_angle
        factors = [factor for factor, _ in draws["tmm"][:common]]
        assert np.std(factors) > 0.01  # the spring error of field-harsh (20 %): real draws, not the identity
        per_seed.append(draws["tmm"][:3])
    assert len(per_seed) == 2 and per_seed[0] != per_seed[1]  # another seed meets other draws


@pytest.fixture(scope="module")
def quick_track(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict]:
    """``slip-bench rl-benchmark --robust --quick`` (the shipped quick section), uninterrupted."""
    from slip_bench.cli import main

    out = tmp_path_factory.mktemp("reports") / "robust"
    assert main(["rl-benchmark", "--robust", "--quick", "--out", str(out)]) == 0
    return out, json.loads((out / "robust_track.json").read_text())


@pytest.mark.slow
def test_quick_track_pairs_every_row_with_tmm_and_splits_learners_over_seeds(quick_track) -> None:
    from evaluation.rl_benchmark.robust_cells import ROBUST_COLUMNS
    from evaluation.shared.journal import parse_rows

    out, summary = quick_track
    rows = parse_rows((out / "runs.csv").read_text(), ROBUST_COLUMNS)
    names = [r["name"] for r in summary["rows"]]
    assert names == ["tmm", "ppo-residual", "ppo-residual-robust", "ppo-scratch-robust"]
    keys = {name: sorted((r["condition"], r["speed_m_per_s"], r["seed"]) for r in rows if r["row"] == name)
            for name in names}
    assert all(keys[name] == keys["tmm"] for name in names) and len(keys["tmm"]) == 19
    for learner in ("ppo-residual-robust", "ppo-scratch-robust"):
        mine = [r for r in rows if r["row"] == learner]
        seeds = {r["model_seed"] for r in mine}
        assert seeds == {"1000", "1001"}
        # Test seed index i runs on seed model i mod 2: seed 20000 on 1000, 20001 on 1001.
        assert all(int(r["model_seed"]) - 1000 == int(r["seed"]) - 20000 for r in mine)
        assert summary["learning_curves"][learner]["runs"] == 2
    # The JSON's numbers are the rows': one condition's fall rate and its Wilson interval, recomputed.
    cell = summary["conditions"]["curb_up_m 0.15"]["rows"]["tmm"]
    curb = [r for r in rows if r["row"] == "tmm" and r["condition"] == "curb_up_m 0.15"]
    assert cell["runs"] == len(curb) == 2 and cell["falls"] == sum(r["fell"] == "1" for r in curb)
    score = summary["robustness_score"]["tmm"]
    assert 0.0 <= score["mean"] <= 1.0 and set(score["per_family"]) == {
        "terrain_step_std_m", "push_impulse_n_s", "random_walk_std_m", "curb_up_m", "stairs_m"}
    assert (out / "report.md").read_text().startswith("# RL benchmark, robust track")
    assert (out / "learning_curves.png").stat().st_size > 0


@pytest.mark.slow
def test_an_interrupted_track_resumes_to_the_uninterrupted_rows(quick_track, tmp_path: Path) -> None:
    from evaluation.rl_benchmark.robust_cells import DETERMINISTIC_COLUMNS, ROBUST_COLUMNS
    from evaluation.rl_benchmark.robust_track import run_robust_track
    from evaluation.shared.journal import parse_rows

    out, _ = quick_track
    reference = parse_rows((out / "runs.csv").read_text(), ROBUST_COLUMNS)
    # The same trained runs (copied: a finished run is reused, never retrained), a new report.
    resumed_out = tmp_path / "robust"
    shutil.copytree(out.with_name(f"{out.name}.training"), tmp_path / "robust.training")
    config = load_robust_track(Path(__file__).resolve().parent.parent / "configs" / "rl_benchmark_robust.yaml",
                               quick=True)
    seen = []

    def stop_after_five(row) -> None:
        seen.append(row)
        if len(seen) == 5:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_robust_track(config, resumed_out, resume=True, quick=True, progress=False, on_cell=stop_after_five)
    assert not (resumed_out / "runs.csv").exists()  # nothing half-written
    summary = run_robust_track(config, resumed_out, resume=True, quick=True, progress=False)
    assert summary["evaluation"]["reused"] == 5 and summary["evaluation"]["computed"] == len(reference) - 5
    rows = parse_rows((resumed_out / "runs.csv").read_text(), ROBUST_COLUMNS)
    assert [{k: r[k] for k in DETERMINISTIC_COLUMNS} for r in rows] == \
        [{k: r[k] for k in DETERMINISTIC_COLUMNS} for r in reference]
