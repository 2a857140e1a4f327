"""RL Baselines3 Zoo out of the box: the README's train and enjoy commands with the shipped
``configs/zoo/ppo.yml``, shrunk to a few hundred hops (the ``zoo`` extra; skipped without rl_zoo3)."""

import os
import subprocess
import sys
from pathlib import Path

import gymnasium as gym
import pytest
import yaml

pytest.importorskip("rl_zoo3")

import slip_env  # noqa: E402, F401  (registers the envs)

pytestmark = pytest.mark.slow  # physics runs: the full tier (.ci/run), not the edit loop

REPO_ROOT = Path(__file__).resolve().parent.parent
CONF_FILE = REPO_ROOT / "configs" / "zoo" / "ppo.yml"
#: Shrinks the shipped hyperparameters to one env and 64-hop rollouts (the README runs them as shipped).
SMALL = ["--hyperparams", "n_envs:1", "n_steps:64", "batch_size:32", "n_epochs:2"]


def _zoo(module: str, *args: str) -> subprocess.CompletedProcess:
    env = {**os.environ, "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl")}
    command = [sys.executable, "-m", module, "--algo", "ppo", "--gym-packages", "slip_env", "--num-threads", "1", *args]
    result = subprocess.run(command, capture_output=True, text=True, cwd=REPO_ROOT, env=env, timeout=600)
    assert result.returncode == 0, f"{' '.join(command)} failed:\n{result.stdout[-3000:]}\n{result.stderr[-3000:]}"
    return result


def test_shipped_config_has_an_entry_per_env_and_valid_env_kwargs() -> None:
    config = yaml.safe_load(CONF_FILE.read_text())
    for env_id in ("SlipHopperResidual-v0", "SlipHopper-v0"):
        entry = config[env_id]
        assert entry["policy"] == "MlpPolicy"
        env = gym.make(env_id, **entry["env_kwargs"])  # the kwargs the zoo will pass are accepted
        assert env.action_space == gym.spaces.Box(-1.0, 1.0, (2,))  # normalised for PPO in both entries
        env.close()


def _saved(path: Path) -> dict:
    """A ``config.yml`` or ``args.yml`` the zoo saved (a pickled OrderedDict) as a dict."""
    return dict(yaml.load(path.read_text(), Loader=yaml.UnsafeLoader))


def _train(env_id: str, log_dir: Path, hops: int, *extra: str) -> Path:
    _zoo(
        "rl_zoo3.train", "--env", env_id, "--conf-file", str(CONF_FILE), "-f", str(log_dir),
        "-n", str(hops), "--seed", "0", "--eval-freq", "-1", *SMALL, *extra,
    )  # fmt: skip
    run_dir = log_dir / "ppo" / f"{env_id}_1"
    assert (run_dir / f"{env_id}.zip").is_file()
    return run_dir


def _episode_lengths(run_dir: Path) -> list[int]:
    rows = (run_dir / "0.monitor.csv").read_text().splitlines()[2:]  # a JSON line, then the header r,l,t
    return [int(row.split(",")[1]) for row in rows]


def test_zoo_trains_and_enjoys_the_residual_env(tmp_path) -> None:
    from stable_baselines3 import PPO

    # --env-kwargs replaces the file's env_kwargs (here max_hops 90 -> 20, for episode ends in 128 hops).
    run_dir = _train("SlipHopperResidual-v0", tmp_path, 128, "--env-kwargs", "max_hops:20")
    model = PPO.load(run_dir / "SlipHopperResidual-v0.zip", device="cpu")
    env = gym.make("SlipHopperResidual-v0")
    assert model.observation_space == env.observation_space and model.action_space == env.action_space
    assert model.num_timesteps == 128
    lengths = _episode_lengths(run_dir)
    assert lengths and all(1 <= n <= 20 for n in lengths)
    result = _zoo(
        "rl_zoo3.enjoy", "--env", "SlipHopperResidual-v0", "-f", str(tmp_path), "--exp-id", "0",
        "-n", "25", "--no-render", "--deterministic",
    )  # fmt: skip
    assert f"Loading {run_dir / 'SlipHopperResidual-v0.zip'}" in result.stdout
    assert "Episode Length" in result.stdout and "Mean reward" in result.stdout


def test_zoo_trains_the_normalized_base_env_with_vecnormalize(tmp_path) -> None:
    from stable_baselines3 import PPO

    run_dir = _train("SlipHopper-v0", tmp_path, 64)
    saved = _saved(run_dir / "SlipHopper-v0" / "config.yml")
    assert saved["env_kwargs"] == {"normalize_actions": True, "max_hops": 90}
    assert saved["normalize"] == "{'norm_obs': True, 'norm_reward': False}"
    assert (run_dir / "SlipHopper-v0" / "vecnormalize.pkl").is_file()
    model = PPO.load(run_dir / "SlipHopper-v0.zip", device="cpu")
    assert model.action_space == gym.spaces.Box(-1.0, 1.0, (2,))  # the file's env_kwargs took effect
