"""``slip-bench rl-benchmark`` end to end on a tiny config: ``--quick`` trains SAC and PPO-from-scratch
seeds, evaluates them and TMM, writes the report; the models load and play as trained; ``--resume``
reuses every run and cached episode; TMM's number is an independent episode's."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from slip_bench.cli import main

pytestmark = pytest.mark.slow  # four tiny trainings (stable-baselines3, torch) in fresh processes

#: The default section is the shipped one's size; --quick must take the tiny quick section instead.
BENCHMARK = """\
rl_benchmark:
  learners: [ppo-residual, ppo-scratch, sac-residual]
  seeds: 5
  total_timesteps: 6144
  eval_every_steps: 1024
quick:
  learners: [ppo-scratch, sac-residual]
  seeds: 2
  total_timesteps: 64
  eval_every_steps: 64
  profiles: [paper]
  test_seeds: [0]
  bootstrap_samples: 100
  workers: 2
  place_shipped: false
"""

#: Shared by both learners: one env, a 30-hop training episode, one evaluation on the validation profile.
TRAINING = """\
  n_envs: 1
  seed: 1000
training:
  hops_per_episode: 30
  eval_profile: validation
  eval_seed: 10000
"""
PPO_SCRATCH = "ppo:\n  n_steps: 32\n  batch_size: 32\n  n_epochs: 1\n" + TRAINING[TRAINING.index("  n_envs"):] + \
    "learner:\n  algorithm: ppo\n  action: scratch\n"
SAC_RESIDUAL = "ppo:\n" + TRAINING + "sac:\n  learning_starts: 16\n  batch_size: 16\n  buffer_size: 1000\n" \
    "learner:\n  algorithm: sac\n  action: residual\n"


@pytest.fixture(scope="module")
def benchmark(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path, dict]:
    folder = tmp_path_factory.mktemp("configs")
    (folder / "rl_benchmark.yaml").write_text(BENCHMARK)
    (folder / "ppo_scratch.yaml").write_text(PPO_SCRATCH)
    (folder / "sac_residual.yaml").write_text(SAC_RESIDUAL)
    out = tmp_path_factory.mktemp("reports") / "rl-benchmark"
    assert main(["rl-benchmark", "--config", str(folder / "rl_benchmark.yaml"), "--quick", "--out", str(out)]) == 0
    return folder, out, json.loads((out / "rl_benchmark.json").read_text())


def test_quick_trains_every_learner_seed_and_writes_the_whole_report(benchmark: tuple[Path, Path, dict]) -> None:
    _, out, summary = benchmark
    assert sorted(p.name for p in out.iterdir()) == sorted(
        [".slip-bench-report", "learning_curves.png", "ratios.png", "report.md", "rl_benchmark.json"])
    assert summary["config"]["quick"] is True and summary["budget_hops"] == 64
    assert summary["config"]["learners"] == ["ppo-scratch", "sac-residual"]
    for learner, seeds in (("ppo-scratch", [1000, 1001]), ("sac-residual", [1000, 1001])):
        runs = summary["runs"][learner]
        assert [(r["seed"], r["status"], r["num_timesteps"], r["reused"]) for r in runs] == [
            (s, "finished", 64, False) for s in seeds]
        ratios = summary["learners"][learner]["profiles"]["paper"]["per_run_ratio"]  # runs x test seeds
        assert len(ratios) == 2 and all(len(row) == 1 and math.isfinite(row[0]) and row[0] > 0 for row in ratios)
    report = (out / "report.md").read_text()
    assert "ppo-scratch" in report and "sac-residual" in report


def test_the_report_s_learning_curves_png_is_the_figure_of_its_curves(benchmark: tuple[Path, Path, dict],
                                                                      tmp_path: Path) -> None:
    """The PNG beside the report is the figure of the curves in ``rl_benchmark.json``: the docs page, which keeps
    only those curves, draws the same bytes."""
    from evaluation.rl_benchmark.plots import learning_curve_data, plot_learning_curves

    _, out, summary = benchmark
    kept = learning_curve_data(summary)
    assert sorted(kept["learners"]) == ["ppo-scratch", "sac-residual"]
    for entry in kept["learners"].values():
        assert entry["runs"] == 2 and entry["learning_curve"]["timesteps"][-1] == 64
    fig = plot_learning_curves(kept, tmp_path / "redrawn.png")
    assert (tmp_path / "redrawn.png").read_bytes() == (out / "learning_curves.png").read_bytes()
    assert fig.axes[0].get_xlabel() == "training hops"


def test_tmm_s_test_number_is_an_independent_episode_s(benchmark: tuple[Path, Path, dict]) -> None:
    from baselines.registry import make_policy
    from slip_env.hopper import SlipHopperEnv
    from slip_env.profiles import make_profile

    _, _, summary = benchmark
    env = SlipHopperEnv()
    policy = make_policy("tmm", env)
    profile = make_profile("paper")
    observation, _ = env.reset(seed=0, options={"speed_profile": profile})
    policy.reset()
    errors = []
    for _ in range(profile.num_hops):
        observation, _, terminated, truncated, info = env.step(policy.predict(observation)[0])
        errors.append(info["forward_speed"] - info["target_speed"])
        assert not terminated
    assert truncated
    expected = math.sqrt(sum(e * e for e in errors) / len(errors))
    assert summary["tmm"]["test_speed_rmse_m_per_s"]["paper"] == [pytest.approx(expected, rel=1e-12)]


def test_the_trained_models_load_and_play_as_they_were_trained(benchmark: tuple[Path, Path, dict]) -> None:
    from residual_checks import assert_plays_as_in_its_training_wrapper

    from agents.config import zip_config
    from agents.scratch import ScratchObservation
    from baselines.registry import make_policy
    from slip_env.hopper import SlipHopperEnv

    _, out, _ = benchmark
    training = out.with_name(f"{out.name}.training")
    sac_model = training / "sac-residual" / "seed-1000" / "best" / "best_model.zip"
    base = SlipHopperEnv()
    sac = make_policy("sac-residual", base, model_path=str(sac_model))
    assert type(sac.model).__name__ == "SAC" and sac.name == "sac-residual"
    assert_plays_as_in_its_training_wrapper(sac, zip_config(sac_model), {})

    scratch_model = training / "ppo-scratch" / "seed-1000" / "best" / "best_model.zip"
    scratch = make_policy("ppo-scratch", base, model_path=str(scratch_model))
    assert type(scratch.model).__name__ == "PPO"
    # Its SI action is the model's normalised action on the scratch observation, mapped as the
    # normalised env it trained in maps it: the twin env stepped with that action lands the same hop
    # (to the float32 rounding of the SI action the policy hands over).
    twin = ScratchObservation(SlipHopperEnv(normalize_actions=True))
    observation, _ = base.reset(seed=0, options={"target_speed": 2.0})
    features, _ = twin.reset(seed=0, options={"target_speed": 2.0})
    for _ in range(3):
        action = scratch.predict(observation, deterministic=True)[0]
        normalised = scratch.model.predict(features, deterministic=True)[0]
        observation, _, _, _, info = base.step(action)
        features, _, _, _, twin_info = twin.step(normalised)
        for key in ("stiffness", "commanded_touchdown_angle", "forward_speed", "apex_height", "stance_time"):
            assert info[key] == pytest.approx(twin_info[key], rel=1e-6), key
        np.testing.assert_allclose(observation, twin.unwrapped.episode.observation, rtol=1e-5)


def test_resume_reuses_every_run_and_episode_and_a_second_run_needs_it(
        benchmark: tuple[Path, Path, dict], capsys: pytest.CaptureFixture[str]) -> None:
    folder, out, first = benchmark
    episodes = out.with_name(f"{out.name}.training") / "test_episodes.json"
    cached = episodes.read_text()
    config = str(folder / "rl_benchmark.yaml")
    assert main(["rl-benchmark", "--config", config, "--quick", "--out", str(out)]) == 2
    assert "pass --resume" in capsys.readouterr().err
    assert main(["rl-benchmark", "--config", config, "--quick", "--out", str(out), "--resume"]) == 0
    again = json.loads((out / "rl_benchmark.json").read_text())
    assert all(r["reused"] for runs in again["runs"].values() for r in runs)
    assert episodes.read_text() == cached  # every episode from the cache: nothing added
    assert again["learners"] == first["learners"] and again["tmm"] == first["tmm"]
