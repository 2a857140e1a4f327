"""Speed of SlipHopper-v0 beside raw ``mujoco.mj_step`` on the same model, in the same run.

Prints hops/s and physics steps/s of the env (a constant, steady hopping action at 2 m/s) and the
raw stepping rate of the same compiled model (``mj_step(m, d, nstep=...)`` from a hopping state, no
Python in the loop), then the ratio env/raw. Medians over ``--repeats`` repeats.

    python benchmarks/bench_env.py [--hops 60] [--repeats 5]
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import mujoco
import numpy as np

# Run as a script from a checkout: import this worktree's packages, not an installed copy.
sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
from slip_env.hopper import SlipHopperEnv  # noqa: E402


def bench_env(hops: int) -> tuple[float, float]:
    env = SlipHopperEnv()
    env.reset(seed=0, options={"target_speed": 2.0})
    action = np.array([7402.0, 0.34], dtype=np.float32)
    steps0 = env.sim.physics_steps
    start = time.perf_counter()
    for _ in range(hops):
        *_, terminated, truncated, _ = env.step(action)
        if terminated or truncated:
            env.reset(options={"target_speed": 2.0})
    elapsed = time.perf_counter() - start
    return hops / elapsed, (env.sim.physics_steps - steps0) / elapsed


def bench_raw(steps: int) -> float:
    env = SlipHopperEnv()
    env.reset(seed=0, options={"target_speed": 2.0})
    model, data = env.sim.model, env.sim.data
    model.jnt_stiffness[env.sim.ids.leg_joint] = 7402.0
    start = time.perf_counter()
    mujoco.mj_step(model, data, nstep=steps)
    return steps / (time.perf_counter() - start)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--hops", type=int, default=60)
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    env_runs = [bench_env(args.hops) for _ in range(args.repeats)]
    steps_per_hop = statistics.median(s / h for h, s in env_runs)
    raw_runs = [bench_raw(int(steps_per_hop * args.hops)) for _ in range(args.repeats)]
    hops_per_s = statistics.median(h for h, _ in env_runs)
    env_steps_per_s = statistics.median(s for _, s in env_runs)
    raw_steps_per_s = statistics.median(raw_runs)
    print(
        f"mujoco {mujoco.__version__}, {args.repeats} repeats of {args.hops} hops, "
        f"~{steps_per_hop:.0f} physics steps/hop"
    )
    print(f"env:  {hops_per_s:8.1f} hops/s   {env_steps_per_s:10.0f} physics steps/s")
    print(f"raw mj_step:               {raw_steps_per_s:10.0f} physics steps/s")
    print(f"ratio env/raw: {env_steps_per_s / raw_steps_per_s:.2f}")


if __name__ == "__main__":
    main()
