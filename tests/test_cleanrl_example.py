"""``examples/cleanrl_ppo_residual.py``: its Gymnasium 1.x vector stack reports every finished
episode's return and hop count in ``infos["episode"]`` / ``infos["_episode"]``, checked against rewards
and hops counted here; the same check fails on stacks that lose the statistics; the script trains and
prints them."""

from __future__ import annotations

import importlib.util
import re
import subprocess
import sys
from collections.abc import Callable, Iterator, Mapping
from pathlib import Path
from types import ModuleType
from typing import Any

import gymnasium as gym
import numpy as np
import pytest

REPO_ROOT = Path(__file__).resolve().parent.parent
EXAMPLE_PATH = REPO_ROOT / "examples" / "cleanrl_ppo_residual.py"
MAX_HOPS = 3  # short episodes: each sub-env ends one every MAX_HOPS + 1 vector steps (one is the reset)
NUM_ENVS = 2
VECTOR_STEPS = 2 * (MAX_HOPS + 1) + 1  # two whole episodes per sub-env, the second after an autoreset

Episode = tuple[int, float, int]  # (sub-env index, return, length in hops)


@pytest.fixture(scope="module")
def example() -> Iterator[ModuleType]:
    """The example script as a module (it is a file to run, not a package, so it is loaded by path)."""
    spec = importlib.util.spec_from_file_location("cleanrl_ppo_residual", EXAMPLE_PATH)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # dataclasses look the module up by name
    spec.loader.exec_module(module)
    yield module
    del sys.modules[spec.name]


def _cleanrl_master_reading(infos: Mapping[str, Any]) -> list[Episode]:
    """CleanRL's ``ppo_continuous_action.py`` reading (master, written for Gymnasium 0.29): a list of per-env
    dicts under ``final_info``, which a Gymnasium 1.x vector env in its default mode never sends."""
    episodes = []
    if "final_info" in infos:
        for i, info in enumerate(infos["final_info"]):
            if info and "episode" in info:
                episodes.append((i, float(info["episode"]["r"]), int(info["episode"]["l"])))
    return episodes


def _run(
    envs: gym.vector.VectorEnv, read: Callable[[Mapping[str, Any]], list[Episode]]
) -> tuple[list[Episode], list[Episode]]:
    """Step ``envs`` (next-step autoreset) with seeded random actions; return the episodes ``read`` found in
    the infos and the episodes counted here from the rewards and the env's own hop index."""
    envs.action_space.seed(5)
    envs.reset(seed=3)
    reported: list[Episode] = []
    counted: list[Episode] = []
    returns, hops = np.zeros(NUM_ENVS), np.zeros(NUM_ENVS, dtype=int)
    resetting = np.zeros(NUM_ENVS, dtype=bool)
    for _ in range(VECTOR_STEPS):
        _, reward, terminated, truncated, infos = envs.step(envs.action_space.sample())
        reported.extend(read(infos))
        for i in range(NUM_ENVS):
            if resetting[i]:  # this step reset sub-env i: no hop, reward 0
                assert reward[i] == 0.0 and not infos.get("_hop", np.zeros(NUM_ENVS, dtype=bool))[i]
                continue
            returns[i] += reward[i]
            hops[i] += 1
            assert infos["hop"][i] == hops[i] - 1  # the env's own index of the hop just made
            if terminated[i] or truncated[i]:
                counted.append((i, float(returns[i]), int(hops[i])))
                returns[i], hops[i] = 0.0, 0
        resetting = np.logical_or(terminated, truncated)
    return reported, counted


def assert_reports_every_episode(reported: list[Episode], counted: list[Episode]) -> None:
    """Every episode counted here was reported, in order, with its return (to float rounding) and hop count."""
    assert len(counted) >= 2 * NUM_ENVS, "the run must end episodes both before and after an autoreset"
    assert [(i, length) for i, _, length in reported] == [(i, length) for i, _, length in counted]
    assert [r for _, r, _ in reported] == pytest.approx([r for _, r, _ in counted], rel=1e-12, abs=1e-12)


def test_the_example_stack_reports_each_episode_return_and_hop_count(example: ModuleType) -> None:
    envs = example.make_envs(NUM_ENVS, MAX_HOPS)
    try:
        assert envs.metadata["autoreset_mode"] == gym.vector.AutoresetMode.NEXT_STEP
        reported, counted = _run(envs, example.finished_episodes)
    finally:
        envs.close()
    assert_reports_every_episode(reported, counted)
    assert {length for _, _, length in counted} == {MAX_HOPS}  # truncations: random residuals do not fall in 3 hops


def _without_statistics(example: ModuleType) -> gym.vector.VectorEnv:
    envs = gym.make_vec(example.ENV_ID, num_envs=NUM_ENVS, vectorization_mode="sync", max_hops=MAX_HOPS)
    return gym.wrappers.vector.ClipAction(envs)


def _statistics_told_same_step(example: ModuleType) -> gym.vector.VectorEnv:
    """The statistics wrapper on a next-step env whose metadata claims same-step autoreset: it counts each
    reset step into the next episode."""
    envs = gym.make_vec(example.ENV_ID, num_envs=NUM_ENVS, vectorization_mode="sync", max_hops=MAX_HOPS)
    envs.metadata = {**envs.metadata, "autoreset_mode": gym.vector.AutoresetMode.SAME_STEP}
    return gym.wrappers.vector.RecordEpisodeStatistics(envs)


@pytest.mark.parametrize(
    ("make", "reading"),
    [
        (_without_statistics, "example"),
        (lambda example: example.make_envs(NUM_ENVS, MAX_HOPS), "cleanrl_final_info"),
        (_statistics_told_same_step, "example"),
    ],
    ids=["no-statistics-wrapper", "old-final-info-reading", "statistics-miscount-reset-steps"],
)
def test_the_check_fails_on_a_stack_that_loses_the_statistics(
    example: ModuleType, make: Callable[[ModuleType], gym.vector.VectorEnv], reading: str
) -> None:
    read = example.finished_episodes if reading == "example" else _cleanrl_master_reading
    envs = make(example)
    try:
        reported, counted = _run(envs, read)
    finally:
        envs.close()
    with pytest.raises(AssertionError):
        assert_reports_every_episode(reported, counted)


def test_finished_episodes_reads_only_the_masked_entries(example: ModuleType) -> None:
    infos = {
        "episode": {"r": np.array([0.0, 2.5, 7.0]), "l": np.array([0, 3, 9]), "t": np.zeros(3)},
        "_episode": np.array([False, True, True]),
    }
    assert example.finished_episodes(infos) == [(1, 2.5, 3), (2, 7.0, 9)]
    assert example.finished_episodes({"hop": np.array([1, 2, 3]), "_hop": np.ones(3, dtype=bool)}) == []


def test_advantages_mask_the_reset_step_and_bootstrap_only_truncations(example: ModuleType) -> None:
    # One sub-env, four steps: a hop, a truncating hop, the reset step, a hop; values are distinct so that
    # every bootstrap is visible. Hand-computed with gamma = 0.5, lambda = 1.
    rewards = np.array([[1.0], [2.0], [0.0], [4.0]])
    values = np.array([[10.0], [20.0], [30.0], [40.0]])  # values[2]: the truncated episode's final observation
    next_value = np.array([50.0])
    dones = np.array([[0.0], [1.0], [0.0], [0.0]])
    valid = np.array([[1.0], [1.0], [0.0], [1.0]])
    truncated = example.advantages(rewards, values, next_value, np.zeros_like(dones), dones, valid, 0.5, 1.0)
    # step 3: 4 + 0.5 * 50 - 40 = -11; step 1: 2 + 0.5 * 30 - 20 = -3; step 0: 1 + 0.5 * 20 - 10 + 0.5 * -3 = -0.5
    np.testing.assert_allclose(truncated[:, 0], [-0.5, -3.0, 0.0, -11.0])
    terminated = example.advantages(rewards, values, next_value, dones, dones, valid, 0.5, 1.0)
    # a termination does not bootstrap: step 1: 2 - 20 = -18; step 0: 1 + 10 - 10 + 0.5 * -18 = -8
    np.testing.assert_allclose(terminated[:, 0], [-8.0, -18.0, 0.0, -11.0])


@pytest.mark.parametrize(
    ("flag", "value"),
    [("--total-timesteps", "0"), ("--num-envs", "-1"), ("--gamma", "1.5"), ("--learning-rate", "0")],
)
def test_a_bad_argument_is_refused_by_name(example: ModuleType, flag: str, value: str, capsys) -> None:
    with pytest.raises(SystemExit):
        example.parse_args([flag, value])
    assert f"error: {flag} must be" in capsys.readouterr().err


def test_the_example_trains_a_tiny_budget_and_prints_episodic_returns() -> None:
    command = [
        sys.executable, str(EXAMPLE_PATH), "--total-timesteps", "64", "--num-envs", "2", "--num-steps", "16",
        "--max-hops", str(MAX_HOPS), "--seed", "4",
    ]  # fmt: skip
    out = subprocess.run(command, capture_output=True, text=True, timeout=300, check=True, cwd=REPO_ROOT).stdout
    lines = re.findall(r"^global_step=(\d+), episodic_return=(\S+), episodic_length=(\d+)$", out, flags=re.M)
    # 64 hops of 3-hop episodes on 2 envs: at least 64 // 3 - 2 whole episodes.
    assert len(lines) >= 64 // MAX_HOPS - NUM_ENVS
    assert all(int(length) == MAX_HOPS and np.isfinite(float(r)) for _, r, length in lines)
    last_hops = int(re.findall(r"^hops=(\d+), ", out, flags=re.M)[-1])
    assert 64 <= last_hops < 64 + NUM_ENVS  # the budget, to within one vector step
