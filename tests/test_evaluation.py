"""The evaluation harness: every policy runs a low-speed profile; runs resume; the CLI writes a report."""

import json
import math
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import slip_env  # noqa: F401
from baselines.policies import POLICIES
from baselines.registry import make_policy
from evaluation.runs.run_spec import RunLog, RunSpec, make_specs
from evaluation.runs.runner import run_all
from evaluation.shared.episode import LOG_COLUMNS, run_episode
from evaluation.shared.metrics import METRIC_NAMES
from slip_bench.cli import main
from slip_common.config import ConfigError
from slip_env.profiles import make_profile


@pytest.mark.slow
@pytest.mark.parametrize("name", [*sorted(POLICIES), "ppo-residual"])
def test_each_policy_completes_a_low_speed_profile(name: str) -> None:
    """Every analytic policy, and the shipped residual model, on 1 -> 1.5 -> 2 m/s."""
    from baselines.protocol import Policy

    env = gym.make("SlipHopper-v0")
    profile = make_profile("low")
    policy = make_policy(name, env)
    assert isinstance(policy, Policy) and policy.name == name  # one protocol, the learned policy too
    columns, termination = run_episode(env, policy, profile, seed=0)
    assert termination is None, f"{name} fell ({termination})"
    assert columns["hop"].size == profile.num_hops
    assert set(columns) == set(LOG_COLUMNS)
    assert np.all(np.isfinite(columns["forward_speed"]))
    # The last target is 2 m/s: over its last 8 hops the speed error's RMSE is at most the README's settled
    # RMSE of these policies (0.06-0.18 m/s on the paper profile) plus a margin for the short profile.
    settled = columns["forward_speed"][-8:] - 2.0
    assert math.sqrt(np.mean(settled**2)) <= 0.2, settled


def test_runs_resume_from_the_cache(tmp_path: Path) -> None:
    specs = make_specs(["tmm", "raibert"], "low", [0])
    executed = []

    def fake_execute(spec):
        # Every execution and every column gets its own numbers, and a run its own termination: a log read
        # back from the cache is told from a recomputed one, and a column or termination mixed up shows.
        executed.append(spec.key)
        columns = {name: np.arange(3) + 10.0 * len(executed) + 0.01 * i for i, name in enumerate(LOG_COLUMNS)}
        return RunLog(spec, columns, "fall_height" if spec.policy == "raibert" else "no_apex")

    run_all(specs, tmp_path, workers=1, progress=False, execute=fake_execute)
    assert executed == [s.key for s in specs]
    (tmp_path / f"{specs[1].key}.csv").write_text("hop\n0\n")  # a cut file is redone, not trusted
    second = run_all(specs, tmp_path, workers=1, progress=False, execute=fake_execute)
    assert executed == [s.key for s in specs] + [specs[1].key]
    # The intact run is the first execution's, read back whole from its file; the cut one the third execution's.
    for i, name in enumerate(LOG_COLUMNS):
        np.testing.assert_array_equal(second[0].columns[name], np.arange(3) + 10.0 + 0.01 * i, err_msg=name)
        np.testing.assert_array_equal(second[1].columns[name], np.arange(3) + 30.0 + 0.01 * i, err_msg=name)
    assert (second[0].termination, second[1].termination) == ("no_apex", "fall_height")


@pytest.mark.slow
def test_evaluate_command_writes_the_report(tmp_path: Path, configs_dir: Path) -> None:
    out = tmp_path / "eval"
    code = main(["evaluate", "--config", str(configs_dir / "evaluation.yaml"), "--policies", "tmm,hmm",
                 "--profile", "low", "--seeds", "2", "--workers", "2", "--out", str(out), "--no-progress"])
    assert code == 0
    metrics = json.loads((out / "metrics.json").read_text())
    assert list(metrics) == ["tmm", "hmm"]
    for policy in metrics.values():
        assert set(METRIC_NAMES) <= set(policy)
        assert all(set(v) >= {"mean", "std"} for v in policy.values())
        assert policy["falls"]["mean"] == 0.0
    assert len(list((out / "logs").glob("*.csv"))) == 4
    assert "| tmm |" in (out / "report.md").read_text()
    assert not list(tmp_path.glob(".*")), "no staging or cache folder may be left behind"


def test_evaluate_rejects_bad_input_by_name(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    cases = [
        (["--policies", "tmm,pid"], "'pid'"),
        (["--profile", "moon"], "unknown speed profile 'moon'"),
        (["--seeds", "0"], "seeds must be >= 1"),
        (["--model", str(tmp_path / "missing.zip")], "missing.zip"),
        (["--config", str(tmp_path / "none.yaml")], "config file not found"),
        (["policy.kp_m_per_m_per_s=-1"], "kp_m_per_m_per_s must be >= 0"),
        (["policy.kp=1"], "command line: policy: unknown key(s) 'kp'; known keys: braking_margin_deg"),
        (["polcy.kp=1"], "command line: unknown section(s) 'polcy'; known sections: controller, env, evaluation, "
                         "hopper, policy, strategy (in 'polcy.kp')"),
        (["env.max_hops=0"], "max_hops must be in [1"),
        (["max_hops=5"], "expected section.key=value"),
    ]
    for extra, message in cases:
        assert main(["evaluate", "--out", str(tmp_path / "x"), "--no-progress", *extra]) == 2
        assert message in capsys.readouterr().err
    assert not (tmp_path / "x").exists()
    with pytest.raises(ConfigError, match="'pid'"):  # the Python API raises instead of printing
        from evaluation.runs.config import EvaluationConfig
        from evaluation.runs.evaluate import evaluate

        evaluate(EvaluationConfig(policies=("pid",)), tmp_path / "y")


def test_command_line_overrides_reach_the_gains_and_every_run_env(configs_dir: Path) -> None:
    import argparse

    from evaluation.runs.evaluate import configure_parser, resolve_config
    from evaluation.runs.run_spec import make_specs

    parser = argparse.ArgumentParser()
    configure_parser(parser)
    args = parser.parse_args(["--config", str(configs_dir / "evaluation.yaml"), "policy.kp_m_per_m_per_s=0.1",
                              "evaluation.seeds=2", "env.max_hops=40", "strategy.stance_time_min_s=0.06"])
    config, gains, env_overrides = resolve_config(args)
    assert gains.kp_m_per_m_per_s == 0.1 and config.seeds == 2
    assert env_overrides == {"env.max_hops": 40, "strategy.stance_time_min_s": 0.06}
    spec = make_specs(["tmm"], "low", [0], env_kwargs=env_overrides, gains=gains)[0]
    assert spec.gains.kp_m_per_m_per_s == 0.1  # the frozen gains travel with the run, no file is re-read


def test_shipped_model_joins_the_main_job() -> None:
    from agents.residual_policy import shipped_model_path
    from evaluation.run_all import available_policies

    assert shipped_model_path().is_file()
    assert available_policies(("tmm", "hmm")) == ("tmm", "hmm", "ppo-residual")


@pytest.mark.slow
def test_clipped_actions_of_a_run_are_counted_in_its_metrics() -> None:
    """A policy that asks for a too-stiff leg on hop 1 of 3: the env clips it, the log and metrics count one."""
    from evaluation.shared.metrics import episode_metrics
    from slip_env.profiles import ConstantProfile

    env = gym.make("SlipHopper-v0", max_hops=3)
    tmm = make_policy("tmm", env)

    class TooStiffOnce:
        hop = 0

        def reset(self) -> None:
            tmm.reset()

        @property
        def last_decision(self):
            return tmm.last_decision

        def predict(self, observation, deterministic=True):
            action, _ = tmm.predict(observation)
            self.hop += 1
            if self.hop == 2:
                action[0] = 10 * env.unwrapped.config.env.stiffness_max_n_per_m
            return action, None

    columns, termination = run_episode(env, TooStiffOnce(), ConstantProfile(2.0), seed=0)
    np.testing.assert_array_equal(columns["action_clipped"], [0.0, 1.0, 0.0])
    assert columns["stiffness"][1] == pytest.approx(env.unwrapped.config.env.stiffness_max_n_per_m)
    assert episode_metrics(columns, termination is not None)["action_clipped_hops"] == 1.0


def test_a_run_key_gives_back_its_spec_and_a_malformed_one_is_named():
    spec = RunSpec("ppo-residual", "ultra", 12)
    assert spec.key == "ultra__ppo-residual__seed12"
    back = RunSpec.from_key(spec.key)
    assert (back.policy, back.profile, back.seed) == ("ppo-residual", "ultra", 12)
    for bad in ("ultra__tmm", "ultra__tmm__12", "ultra__tmm__seedx", "a__b__c__seed1"):
        with pytest.raises(ValueError, match="run key"):
            RunSpec.from_key(bad)
