"""``slip-bench rl-benchmark``'s numbers from hand-made runs, against independent references (scipy, counting),
and its config rules."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from config_errors import assert_refused
from scipy import stats

from agents.callbacks import fallen_speed_error, missed_hops_errors
from evaluation.rl_benchmark.benchmark_config import learner_config_path, load_benchmark_config
from evaluation.rl_benchmark.report import markdown_report
from evaluation.rl_benchmark.summary import TrainedRun, first_beat, summarise
from slip_common.config import ConfigError
from slip_env.profiles import MultistepProfile

PROFILES = ("paper", "ultra")
SEEDS = (0, 1, 2)


def _history(rmse: list[float], lengths: list[int]) -> dict:
    return {"timesteps": [100 * (i + 1) for i in range(len(rmse))], "speed_rmse": rmse,
            "ep_lengths": [[n] for n in lengths], "results": [[0.0]] * len(rmse)}


@pytest.fixture(scope="module")
def made() -> tuple[dict, dict]:
    """One summary of hand-made runs (the bootstrap is the slow part: computed once for the module)."""
    return _summary()


def _summary(reps: int = 200) -> tuple[dict, dict]:
    rng = np.random.default_rng(7)
    tmm = {(p, s): 0.2 + 0.01 * s for p in PROFILES for s in SEEDS}
    runs, test_rmse, test_fell, test_cost = {}, {}, {}, {}
    tmm_cost = {(p, s): 0.5 + 0.1 * s for p in PROFILES for s in SEEDS}
    for learner, scale in (("ppo-residual", 0.8), ("ppo-scratch", 1.3)):
        runs[learner] = []
        for seed in range(5):
            run_dir = f"/runs/{learner}/seed-{seed}"
            runs[learner].append(TrainedRun(learner, seed, run_dir, f"{run_dir}/best/best_model.zip",
                                            _history([0.5, 0.3, 0.15], [130, 130, 130])))
            for p in PROFILES:
                for s in SEEDS:
                    test_rmse[(run_dir, p, s)] = tmm[(p, s)] * scale * float(rng.uniform(0.8, 1.2))
                    test_fell[(run_dir, p, s)] = learner == "ppo-scratch" and seed == 0
                    test_cost[(run_dir, p, s)] = tmm_cost[(p, s)] * (1.1 + 0.01 * seed)
    summary = summarise(("ppo-residual", "ppo-scratch"), runs, test_rmse, test_fell, tmm, (0.2, 130), PROFILES,
                        SEEDS, budget_hops=300, reps=reps, seed=0, test_cost=test_cost, tmm_cost=tmm_cost)
    return summary, {"tmm": tmm, "test_rmse": test_rmse, "runs": runs}


def test_ratio_iqm_ci_and_improvement_match_independent_references(made: tuple[dict, dict]) -> None:
    summary, data = made
    for learner, entry in summary["learners"].items():
        for p in PROFILES:
            ratio = np.array([[data["test_rmse"][(r.run_dir, p, s)] / data["tmm"][(p, s)] for s in SEEDS]
                              for r in data["runs"][learner]])
            cell = entry["profiles"][p]
            # IQM: the mean of the middle 50 % of all run x seed scores (scipy's 25 % trimmed mean).
            assert cell["ratio_to_tmm"]["iqm"] == pytest.approx(stats.trim_mean(ratio.ravel(), 0.25))
            assert cell["ratio_to_tmm"]["ci_low"] < cell["ratio_to_tmm"]["iqm"] < cell["ratio_to_tmm"]["ci_high"]
            # Against TMM's ratio of 1: the share of run x seed scores below 1.
            assert cell["probability_of_improvement_over_tmm"]["probability"] == pytest.approx(np.mean(ratio < 1))
    assert summary["learners"]["ppo-scratch"]["profiles"]["paper"]["falls"] == 3  # seed 0 x 3 test seeds
    assert summary["learners"]["ppo-residual"]["profiles"]["paper"]["falls"] == 0
    # Costs 1.10, 1.11, ..., 1.14 x TMM's on every test seed: the IQM of 15 scores is the mean of the middle
    # ones (scipy's 25 % trimmed mean).
    cost = summary["learners"]["ppo-residual"]["profiles"]["paper"]["cost_of_transport_ratio_to_tmm"]
    assert cost["iqm"] == pytest.approx(stats.trim_mean(np.repeat(1.1 + 0.01 * np.arange(5), 3), 0.25))
    assert cost["ci_low"] <= cost["iqm"] <= cost["ci_high"]
    # The residual runs (x 0.8 +- 20 %) beat the scratch runs (x 1.3 +- 20 %) in every pairing.
    assert summary["residual_vs_scratch"]["ppo-residual vs ppo-scratch"]["paper"]["probability"] == 1.0


def test_the_intervals_are_reproducible_and_leave_the_global_random_state_alone(made: tuple[dict, dict]) -> None:
    from evaluation.rl_benchmark.statistics import iqm_with_ci, probability_of_improvement

    scores = np.random.default_rng(3).uniform(0.5, 1.5, (5, 3))
    np.random.seed(123)
    expected_next = np.random.random()
    np.random.seed(123)
    first = iqm_with_ci(scores, 200, 0), probability_of_improvement(scores, np.ones((1, 3)), 200, 0)
    assert np.random.random() == expected_next  # the bootstrap's seeding of NumPy's global state is undone
    again = iqm_with_ci(scores, 200, 0), probability_of_improvement(scores, np.ones((1, 3)), 200, 0)
    assert first == again
    other = iqm_with_ci(scores, 200, 1)
    assert other["iqm"] == first[0]["iqm"] and other["ci_low"] != first[0]["ci_low"]  # the seed does draw
    curve = made[0]["learners"]["ppo-residual"]["learning_curve"]
    assert curve["timesteps"] == [100, 200, 300] and curve["iqm"] == pytest.approx([0.5, 0.3, 0.15])


def test_hops_to_beat_tmm_skip_a_fallen_evaluation_and_censor_at_the_budget(made: tuple[dict, dict]) -> None:
    # 0.1 < 0.2 at step 100, but that episode fell (50 of 130 hops): the first real beat is step 300.
    assert first_beat(_history([0.1, 0.25, 0.15], [50, 130, 130]), 0.2, 130) == 300
    assert first_beat(_history([0.3, 0.25], [130, 130]), 0.2, 130) is None
    summary, _ = made
    hops = summary["learners"]["ppo-residual"]["hops_to_beat_tmm_on_validation"]
    assert hops["per_run"] == [300] * 5 and hops["never"] == 0 and hops["iqm"] == 300


def test_a_fall_scores_the_rest_of_the_profile_at_standstill() -> None:
    profile = MultistepProfile((1.0, 2.0), 3)
    assert missed_hops_errors(profile, 2) == [-1.0, -2.0, -2.0, -2.0]
    assert missed_hops_errors(profile, 6) == []
    assert fallen_speed_error(float("nan"), 2.0) == -2.0 and fallen_speed_error(2.5, 2.0) == 0.5


def _report_summary(made: tuple[dict, dict], **extra) -> dict:
    """The hand-made summary with the run-level keys the report reads."""
    summary = dict(made[0])
    summary.update({
        "config": {"seeds": 5, "test_seeds": list(SEEDS), "quick": False}, "budget_hops": 300,
        "method": {"statistics": "rliable stratified bootstrap", "bootstrap_samples": 300, "bootstrap_seed": 0},
        "runs": {}, "backend": {"training": "local", "evaluation": "local"},
        "wall_time_s": {"training": 1.0, "evaluation": 1.0}, "training_folder": "/x.training", **extra,
    })
    return summary


def test_the_report_names_the_method_the_samples_and_each_learner(made: tuple[dict, dict]) -> None:
    summary = _report_summary(made)
    text = markdown_report(summary, list(PROFILES))
    assert "rliable stratified bootstrap, 300 bootstrap samples" in text
    ratio = summary["learners"]["ppo-residual"]["profiles"]["paper"]["ratio_to_tmm"]
    assert f"| ppo-residual | paper | {ratio['iqm']:.2f} [{ratio['ci_low']:.2f}, {ratio['ci_high']:.2f}] |" in text
    cost = summary["learners"]["ppo-residual"]["profiles"]["paper"]["cost_of_transport_ratio_to_tmm"]
    assert f"| {cost['iqm']:.2f} [{cost['ci_low']:.2f}, {cost['ci_high']:.2f}] |" in text
    assert "| ppo-scratch | ultra |" in text


def test_benchmark_config_quick_section_and_errors(configs_dir: Path, tmp_path: Path) -> None:
    default = load_benchmark_config(configs_dir / "rl_benchmark.yaml")
    quick = load_benchmark_config(configs_dir / "rl_benchmark.yaml", quick=True)
    assert default.seeds >= 5 and set(default.learners) == {"ppo-residual", "ppo-scratch", "sac-residual"}
    assert quick.seeds == 2 and quick.learners == ("ppo-residual", "ppo-scratch")
    assert quick.profiles == default.profiles  # omitted quick keys take the default's
    for learner in default.learners:
        assert learner_config_path(configs_dir / "rl_benchmark.yaml", learner).is_file()
    bad = tmp_path / "bad.yaml"
    assert_refused(load_benchmark_config, bad, [
        ("rl_benchmark:\n  seeds: 1\n", "seeds must be >= 2"),
        ("rl_benchmark:\n  profiles: [validation]\n", "test profiles"),
    ])
    assert_refused(lambda path: load_benchmark_config(path, quick=True), bad,
                   [("rl_benchmark: {}\nquick:\n  seedz: 2\n", "'seedz'")])


def test_the_shipped_model_is_placed_by_counting_the_runs_with_a_lower_mean_ratio(made: tuple[dict, dict]) -> None:
    from evaluation.rl_benchmark.summary import shipped_placement

    runs = np.array([[0.5, 0.75], [0.25, 0.25], [1.0, 1.0], [0.75, 0.5]])  # means 0.625, 0.25, 1.0, 0.625
    placed = shipped_placement(runs, np.array([0.5, 0.75]))  # mean 0.625: only the 0.25 run is lower, ties are not
    assert placed["ratio_mean"] == 0.625
    assert placed["runs_better"] == 1 and placed["runs"] == 4
    assert placed["run_means"] == [0.625, 0.25, 1.0, 0.625]
    assert shipped_placement(runs, np.array([0.1, 0.1]))["runs_better"] == 0

    summary = _report_summary(made, shipped={"ppo-residual": {
        "model": "/m.zip", "seed": 1000, "trained_hops": 23298, "profiles": {p: placed for p in PROFILES}}})
    text = markdown_report(summary, list(PROFILES))
    assert "## The shipped ppo-residual model in the spread" in text
    assert "(seed 1000, 23298 training hops)" in text
    assert f"| {PROFILES[0]} | 0.62 | 1 of 4 | 0.25, 0.62, 0.62, 1.00 |" in text


def test_headroom_to_the_oracle_by_hand(made: tuple[dict, dict]) -> None:
    """``(RMSE - oracle) / (TMM - oracle)``: with the oracle at half TMM's RMSE, a run at 0.8 x TMM has 0.6."""
    from evaluation.rl_benchmark.summary import headroom_matrix, oracle_summary

    assert headroom_matrix(np.array([[0.16, 0.4]]), [0.2, 0.4], [0.1, 0.2])[0].tolist() == pytest.approx([0.6, 1.0])
    with pytest.raises(ValueError, match="not below TMM"):
        headroom_matrix(np.array([[0.16]]), [0.2], [0.2])
    _, data = made
    oracle = {(a, p, s): (0.5 * data["tmm"][(p, s)], a == "full") for a in ("around-tmm", "full")
              for p in PROFILES for s in SEEDS}
    result = oracle_summary(data["runs"], data["test_rmse"], data["tmm"], oracle, ("around-tmm", "full"),
                            PROFILES, SEEDS, 200, 0)
    assert result["action_sets"]["full"]["paper"]["falls"] == 3
    assert result["action_sets"]["around-tmm"]["paper"]["ratio_to_tmm_mean"] == pytest.approx(0.5)
    expected = np.array([[(data["test_rmse"][(r.run_dir, "paper", s)] - 0.5 * data["tmm"][("paper", s)])
                          / (0.5 * data["tmm"][("paper", s)]) for s in SEEDS] for r in data["runs"]["ppo-residual"]])
    headroom = result["headroom"]["ppo-residual"]["paper"]
    assert headroom["iqm"] == pytest.approx(stats.trim_mean(expected.ravel(), 0.25))
    text = markdown_report(_report_summary(made, oracle=result), list(PROFILES))
    assert "## Headroom to the predictive-sampling oracle" in text
    assert f"| ppo-residual | {headroom['iqm']:.2f} [{headroom['ci_low']:.2f}, {headroom['ci_high']:.2f}] |" in text
    assert "| full | 0.50 (3 falls) | 0.50 (3 falls) |" in text


def test_the_shipped_config_runs_the_oracle_and_quick_does_not(configs_dir: Path, tmp_path: Path) -> None:
    default = load_benchmark_config(configs_dir / "rl_benchmark.yaml")
    assert default.oracle_action_sets == ("around-tmm", "full") and default.total_timesteps == 23040
    assert load_benchmark_config(configs_dir / "rl_benchmark.yaml", quick=True).oracle_action_sets == ()
    bad = tmp_path / "bad.yaml"
    bad.write_text("rl_benchmark:\n  oracle_action_sets: [everything]\n")
    with pytest.raises(ConfigError, match="oracle_action_sets"):
        load_benchmark_config(bad)
