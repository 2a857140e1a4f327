"""Training at the env's speed: ``slip-bench train``'s hops/s beside ``n_envs`` x one env process's, and where
the rest goes, in one run.

1. **One env process**: the training env of the config (``agents.training_envs.make_training_env``: random
   1-15 m/s episodes, the learner's wrapper) stepped with a zero action (TMM's own, for the residual) for
   ``--env-hops`` hops in this process; then ``n_envs`` such envs side by side, one process each (what the
   machine's cores give the physics).
2. **Training**: ``agents.train.train`` on the same config for ``--train-hops`` hops into a temporary
   folder, with a profiling callback: the time in rollouts, and within them in ``SubprocVecEnv.step_wait``
   (the learner waiting for its workers), in validation evaluations and in the policy and buffer; the time in
   PPO updates; and, from a timing wrapper inside every worker, the workers' own stepping time, so that the
   lockstep's idle time (a worker waiting for the slowest hop of the step) is measured, not guessed.

    python benchmarks/bench_training.py                       # configs/ppo_residual.yaml, 4,096 training hops
    python benchmarks/bench_training.py --train-hops 8192 --env-hops 600
"""

from __future__ import annotations

import argparse
import dataclasses
import multiprocessing
import tempfile
import time
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np


class TimedStep(gym.Wrapper):
    """Adds ``info["worker_step_s"]``: the wall time of this env's ``step`` (in its own process)."""

    def step(self, action: Any):
        start = time.perf_counter()
        observation, reward, terminated, truncated, info = self.env.step(action)
        info["worker_step_s"] = time.perf_counter() - start
        return observation, reward, terminated, truncated, info


class TimedFactory:
    """``agents.training_envs._EnvFactory`` with :class:`TimedStep` around each worker's env (picklable)."""

    def __init__(self, config: Any) -> None:
        self.config = config

    def __call__(self) -> gym.Env:
        from agents.training_envs import make_training_env

        return TimedStep(make_training_env(self.config))


def env_hops_per_s(config: Any, hops: int, seed: int) -> float:
    """Hops/s of one training env stepped with a zero action in this process (after a 5-hop warm-up)."""
    from agents.training_envs import make_training_env

    env = make_training_env(config)
    action = np.zeros(env.action_space.shape, dtype=env.action_space.dtype)
    env.reset(seed=seed)
    for _ in range(5):
        env.step(action)
    start = time.perf_counter()
    for _ in range(hops):
        _, _, terminated, truncated, _ = env.step(action)
        if terminated or truncated:
            env.reset()
    seconds = time.perf_counter() - start
    env.close()
    return hops / seconds


def _worker(args: tuple[Any, int, int]) -> float:
    return env_hops_per_s(*args)


def profile_training(config: Any, hops: int) -> dict[str, float]:
    """Train ``hops`` hops of ``config`` into a temporary folder and return where the wall time went (s)."""
    from stable_baselines3.common.callbacks import BaseCallback
    from stable_baselines3.common.vec_env import SubprocVecEnv

    import agents.train as train_module
    from agents.callbacks import ResumableEvalCallback

    timings = {"rollouts": 0.0, "updates": 0.0, "step_wait": 0.0, "evaluations": 0.0, "worker_busy": 0.0,
               "worker_slowest": 0.0, "steps": 0}
    original_wait, original_eval = SubprocVecEnv.step_wait, ResumableEvalCallback._on_step

    def timed_wait(self):
        start = time.perf_counter()
        result = original_wait(self)
        timings["step_wait"] += time.perf_counter() - start
        return result

    def timed_eval(self):
        start = time.perf_counter()
        result = original_eval(self)
        timings["evaluations"] += time.perf_counter() - start
        return result

    class Profile(BaseCallback):
        def __init__(self) -> None:
            super().__init__()
            self.mark = time.perf_counter()

        def _on_rollout_start(self) -> None:
            now = time.perf_counter()
            timings["updates"] += now - self.mark  # since the last rollout ended: the update (and the setup)
            self.mark = now

        def _on_rollout_end(self) -> None:
            now = time.perf_counter()
            timings["rollouts"] += now - self.mark
            self.mark = now

        def _on_step(self) -> bool:
            busy = [info["worker_step_s"] for info in self.locals["infos"]]
            timings["worker_busy"] += float(np.sum(busy))
            timings["worker_slowest"] += float(np.max(busy)) * len(busy)
            timings["steps"] += 1
            return True

        def _on_training_end(self) -> None:
            timings["updates"] += time.perf_counter() - self.mark

    SubprocVecEnv.step_wait, ResumableEvalCallback._on_step = timed_wait, timed_eval
    original_factory = train_module._EnvFactory
    train_module._EnvFactory = TimedFactory
    try:
        with tempfile.TemporaryDirectory() as folder:
            start = time.perf_counter()
            train_module.train(config, Path(folder) / "run", progress=False, extra_callbacks=(Profile(),))
            timings["total"] = time.perf_counter() - start
    finally:
        SubprocVecEnv.step_wait, ResumableEvalCallback._on_step = original_wait, original_eval
        train_module._EnvFactory = original_factory
    return timings


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--config", type=Path, default=None, help="training YAML (default: configs/ppo_residual.yaml)")
    parser.add_argument("--train-hops", type=int, default=4096)
    parser.add_argument("--env-hops", type=int, default=400)
    parser.add_argument("--eval-every", type=int, default=2048, help="training.eval_every_steps of the profiled run")
    args = parser.parse_args()

    from agents.config import load_training_config
    from slip_common.config import default_config_path

    config = load_training_config(args.config or default_config_path("ppo_residual.yaml"))
    config = dataclasses.replace(
        config,
        ppo=dataclasses.replace(config.ppo, total_timesteps=args.train_hops),
        training=dataclasses.replace(config.training, eval_every_steps=args.eval_every,
                                     checkpoint_every_steps=10 * args.train_hops, max_wall_time_s=36000.0),
    )
    n_envs = config.ppo.n_envs
    single = env_hops_per_s(config, args.env_hops, seed=0)
    with multiprocessing.get_context("forkserver").Pool(n_envs) as pool:
        side_by_side = pool.map(_worker, [(config, args.env_hops, seed) for seed in range(n_envs)])
    t = profile_training(config, args.train_hops)
    trained = args.train_hops / t["total"]
    lockstep_idle = t["worker_slowest"] - t["worker_busy"]
    print(f"one env process: {single:.1f} hops/s; {n_envs} side by side: {sum(side_by_side):.1f} hops/s "
          f"({', '.join(f'{h:.1f}' for h in side_by_side)})")
    print(f"slip-bench train ({args.train_hops} hops, n_envs {n_envs}): {trained:.1f} hops/s = "
          f"{trained / (n_envs * single):.2f} x n_envs x one process, {trained / sum(side_by_side):.2f} x side by side")
    print(f"where its {t['total']:.1f} s went:")
    print(f"  rollouts        {t['rollouts']:7.1f} s")
    print(f"    waiting for the workers (step_wait) {t['step_wait']:7.1f} s; the workers stepping: "
          f"{t['worker_busy'] / n_envs:.1f} s each on average, the step's slowest {t['worker_slowest'] / n_envs:.1f} s "
          f"(lockstep idle {lockstep_idle / n_envs:.1f} s per worker)")
    print(f"    validation evaluations {t['evaluations']:7.1f} s")
    print(f"    policy, buffer, callbacks {t['rollouts'] - t['step_wait'] - t['evaluations']:7.1f} s")
    print(f"  PPO updates (and setup) {t['updates']:7.1f} s")


if __name__ == "__main__":
    main()
