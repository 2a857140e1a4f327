"""Speed of SlipHopper-v0 beside Gymnasium's ``Hopper-v5`` and raw ``mujoco.mj_step``, in one run.

Prints, as medians over ``--repeats`` interleaved repeats (the machines are shared and noisy):

* SlipHopper-v0 hops/s and physics steps/s under the TMM policy hopping steadily at
  ``--speed`` m/s (one env step = one hop);
* ``Hopper-v5`` env steps/s with seeded random actions (one env step = 4 MuJoCo steps), and the
  ratio SlipHopper hops/s : Hopper-v5 steps/s (issue 9's figure);
* raw ``mj_step`` physics steps/s of the hopper model from a hopping state, and env : raw;
* ``gymnasium.utils.performance.benchmark_step`` of both envs (random actions, its own loop).

    python benchmarks/bench_env.py [--speed 5] [--hops 30] [--repeats 3] [--benchmark-step-s 5]
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import gymnasium as gym
import mujoco
from gymnasium.utils.performance import benchmark_step

# Run as a script from a checkout: import this worktree's packages, not an installed copy.
sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
from baselines.registry import make_policy  # noqa: E402
from slip_env.hopper import SlipHopperEnv  # noqa: E402
from slip_env.profiles import ConstantProfile  # noqa: E402

WARMUP_HOPS = 3


def bench_slip_hopper(speed_m_per_s: float, hops: int) -> tuple[float, float]:
    """(hops/s, physics steps/s) of SlipHopper-v0 under TMM at a steady speed, after a warm-up."""
    env = SlipHopperEnv()
    policy = make_policy("tmm", env)
    options = {"speed_profile": ConstantProfile(speed_m_per_s), "initial_speed": speed_m_per_s}
    obs, _ = env.reset(seed=0, options=options)
    policy.reset()
    for _ in range(WARMUP_HOPS):
        action, _ = policy.predict(obs, deterministic=True)
        obs, *_ = env.step(action)
    steps_before = env.sim.physics_steps
    start = time.perf_counter()
    for _ in range(hops):
        action, _ = policy.predict(obs, deterministic=True)
        obs, _, terminated, truncated, _ = env.step(action)
        if terminated or truncated:
            obs, _ = env.reset(options=options)
            policy.reset()
    elapsed = time.perf_counter() - start
    return hops / elapsed, (env.sim.physics_steps - steps_before) / elapsed


def bench_hopper_v5(steps: int) -> float:
    """Env steps/s of Gymnasium's Hopper-v5 under seeded random actions."""
    env = gym.make("Hopper-v5")
    env.reset(seed=0)
    env.action_space.seed(0)
    start = time.perf_counter()
    for _ in range(steps):
        *_, terminated, truncated, _ = env.step(env.action_space.sample())
        if terminated or truncated:
            env.reset()
    return steps / (time.perf_counter() - start)


def bench_raw(steps: int) -> float:
    """Raw ``mj_step(m, d, nstep)`` steps/s of the hopper model at the stance step size, from a hopping state."""
    env = SlipHopperEnv()
    env.reset(seed=0, options={"target_speed": 2.0})
    model, data = env.sim.model, env.sim.data
    model.jnt_stiffness[env.sim.ids.leg_joint] = 7402.0
    model.opt.timestep = env.sim.stance_timestep_s
    start = time.perf_counter()
    mujoco.mj_step(model, data, nstep=steps)
    return steps / (time.perf_counter() - start)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--speed", type=float, default=5.0, help="steady forward speed of the TMM run, m/s")
    parser.add_argument("--hops", type=int, default=30, help="hops per SlipHopper repeat")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--benchmark-step-s", type=float, default=5.0, help="target duration of benchmark_step, s")
    args = parser.parse_args()

    slip_runs, hopper_runs, raw_runs = [], [], []
    for _ in range(args.repeats):  # interleaved, so a load change hits both sides alike
        slip_runs.append(bench_slip_hopper(args.speed, args.hops))
        hopper_runs.append(bench_hopper_v5(5000))
        raw_runs.append(bench_raw(50_000))
    hops_per_s = statistics.median(h for h, _ in slip_runs)
    physics_per_s = statistics.median(s for _, s in slip_runs)
    hopper_per_s = statistics.median(hopper_runs)
    raw_per_s = statistics.median(raw_runs)
    steps_per_hop = statistics.median(s / h for h, s in slip_runs)
    print(f"mujoco {mujoco.__version__}, gymnasium {gym.__version__}; medians of {args.repeats} interleaved repeats")
    print(
        f"SlipHopper-v0 (TMM, {args.speed:g} m/s): {hops_per_s:8.1f} hops/s  {physics_per_s:9.0f} physics steps/s"
        f"  (~{steps_per_hop:.0f} steps/hop)"
    )
    print(f"Hopper-v5 (random actions):     {hopper_per_s:8.0f} env steps/s")
    print(f"ratio SlipHopper hops/s : Hopper-v5 steps/s = {hops_per_s / hopper_per_s:.4f}")
    print(f"raw mj_step (stance step): {raw_per_s:9.0f} physics steps/s; env/raw {physics_per_s / raw_per_s:.2f}")
    slip_env = SlipHopperEnv()
    slip_step = benchmark_step(slip_env, target_duration=args.benchmark_step_s, seed=0)
    hopper_step = benchmark_step(gym.make("Hopper-v5"), target_duration=args.benchmark_step_s, seed=0)
    print(
        f"gymnasium benchmark_step (random actions): SlipHopper-v0 {slip_step:.1f} steps/s, "
        f"Hopper-v5 {hopper_step:.0f} steps/s, ratio {slip_step / hopper_step:.4f}"
    )


if __name__ == "__main__":
    main()
