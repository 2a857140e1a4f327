"""Speed of SlipHopper-v0 beside Gymnasium's ``Hopper-v5`` and raw ``mujoco.mj_step``, in one run.

Prints, as medians over ``--repeats`` interleaved repeats (the machines are shared and noisy):

* SlipHopper-v0 hops/s and physics steps/s under the TMM policy hopping steadily at
  ``--speed`` m/s (one env step = one hop), and the env's time per physics step;
* raw ``mj_step(m, d, nstep)`` on the same model at the stance step, in contact (the hopper standing
  on its spring, restored every 1,000 steps) and in flight, and env : raw;
* ``Hopper-v5`` env steps/s with seeded random actions (one env step = 4 MuJoCo steps), and the
  ratio SlipHopper hops/s : Hopper-v5 steps/s;
* ``gymnasium.utils.performance.benchmark_step`` of both envs (random actions, its own loop);
* with ``--compare-tree PATH`` (another checkout, e.g. ``git worktree add /tmp/old 071e7e7``): the
  hops/s of both trees timed alternately, each in a fresh process, and their ratio.

The output is one Markdown table (figure, value), which ``docs/scripts/render_results.py import
performance DIR`` reads from ``DIR/bench_env.md``.

    python benchmarks/bench_env.py [--speed 5] [--hops 30] [--repeats 3] [--benchmark-step-s 5]
                                   [--compare-tree PATH]
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import time
from pathlib import Path

WARMUP_HOPS = 3
THIS_TREE = Path(__file__).resolve().parent.parent
RAW_CHUNK_STEPS = 1000


def _import_tree(tree: Path) -> None:
    """Import the packages of ``tree`` (a checkout), not an installed copy."""
    sys.path.insert(0, str(tree))


def bench_slip_hopper(speed_m_per_s: float, hops: int) -> tuple[float, float]:
    """(hops/s, physics steps/s) of SlipHopper-v0 under TMM at a steady speed, after a warm-up."""
    from baselines.registry import make_policy
    from slip_env.hopper import SlipHopperEnv
    from slip_env.profiles import ConstantProfile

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
    import gymnasium as gym

    env = gym.make("Hopper-v5")
    env.reset(seed=0)
    env.action_space.seed(0)
    start = time.perf_counter()
    for _ in range(steps):
        *_, terminated, truncated, _ = env.step(env.action_space.sample())
        if terminated or truncated:
            env.reset()
    return steps / (time.perf_counter() - start)


def bench_raw(steps: int, in_contact: bool) -> float:
    """Raw ``mj_step(m, d, nstep)`` steps/s of the hopper model at the stance step size.

    In contact: standing on its 7402 N/m spring, compressed by the hopper's weight, the foot sphere
    touching the floor, the state restored every :data:`RAW_CHUNK_STEPS` steps so that every step is
    a contact step; in flight: high above the floor.
    """
    import mujoco

    from slip_env.hopper import SlipHopperEnv

    env = SlipHopperEnv()
    env.reset(seed=0, options={"target_speed": 2.0})
    model, data, ids = env.sim.model, env.sim.data, env.sim.ids
    model.jnt_stiffness[ids.leg_joint] = 7402.0
    model.actuator_biasprm[ids.leg_actuator] = 0.0  # the leg servo off: the spring alone carries the body
    model.opt.timestep = env.sim.stance_timestep_s
    mujoco.mj_resetData(model, data)
    hopper = env.config.hopper
    compression = (hopper.mass_kg + hopper.leg_mass_kg) * hopper.gravity_m_per_s2 / 7402.0
    data.qpos[ids.qpos_leg] = compression
    # the foot sphere's centre sits leg_rest_length - foot_radius below the hip at zero compression
    data.qpos[ids.qpos_z] = hopper.leg_rest_length_m - compression - 1e-4 if in_contact else 5.0
    mujoco.mj_forward(model, data)
    qpos, qvel = data.qpos.copy(), data.qvel.copy()
    chunks = max(1, steps // RAW_CHUNK_STEPS)
    contacts = 0
    start = time.perf_counter()
    for _ in range(chunks):
        data.qpos[:], data.qvel[:] = qpos, qvel
        mujoco.mj_step(model, data, nstep=RAW_CHUNK_STEPS)
        contacts += data.ncon
    elapsed = time.perf_counter() - start
    if in_contact and contacts < chunks:
        raise RuntimeError("the in-contact raw benchmark lost its contact")
    return chunks * RAW_CHUNK_STEPS / elapsed


def hops_in_fresh_process(tree: Path, speed_m_per_s: float, hops: int) -> float:
    """SlipHopper-v0 hops/s of the checkout ``tree``, measured in a new Python process."""
    command = [sys.executable, str(Path(__file__).resolve()), "--hops-only", "--tree", str(tree)]
    command += ["--speed", str(speed_m_per_s), "--hops", str(hops)]
    output = subprocess.run(command, check=True, capture_output=True, text=True).stdout
    return float(json.loads(output.strip().splitlines()[-1])["hops_per_s"])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--speed", type=float, default=5.0, help="steady forward speed of the TMM run, m/s")
    parser.add_argument("--hops", type=int, default=30, help="hops per SlipHopper repeat")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--benchmark-step-s", type=float, default=5.0, help="target duration of benchmark_step, s")
    parser.add_argument("--compare-tree", type=Path, help="another checkout to time alternately with this one")
    parser.add_argument("--hops-only", action="store_true", help=argparse.SUPPRESS)
    parser.add_argument("--tree", type=Path, default=THIS_TREE, help=argparse.SUPPRESS)
    args = parser.parse_args()
    _import_tree(args.tree)
    if args.hops_only:
        print(json.dumps({"hops_per_s": bench_slip_hopper(args.speed, args.hops)[0]}))
        return

    import gymnasium as gym
    import mujoco
    from gymnasium.utils.performance import benchmark_step

    from slip_env.hopper import SlipHopperEnv

    slip_runs, hopper_runs, contact_runs, flight_runs = [], [], [], []
    for _ in range(args.repeats):  # interleaved, so a load change hits all sides alike
        slip_runs.append(bench_slip_hopper(args.speed, args.hops))
        hopper_runs.append(bench_hopper_v5(5000))
        contact_runs.append(bench_raw(50_000, in_contact=True))
        flight_runs.append(bench_raw(50_000, in_contact=False))
    hops_per_s = statistics.median(h for h, _ in slip_runs)
    physics_per_s = statistics.median(s for _, s in slip_runs)
    hopper_per_s = statistics.median(hopper_runs)
    contact_per_s, flight_per_s = statistics.median(contact_runs), statistics.median(flight_runs)
    steps_per_hop = statistics.median(s / h for h, s in slip_runs)
    slip_step = benchmark_step(SlipHopperEnv(), target_duration=args.benchmark_step_s, seed=0)
    hopper_step = benchmark_step(gym.make("Hopper-v5"), target_duration=args.benchmark_step_s, seed=0)
    rows = [
        (f"SlipHopper-v0 hops/s (TMM, {args.speed:g} m/s)", f"{hops_per_s:.1f}"),
        ("physics steps per hop", f"{steps_per_hop:.0f}"),
        ("env time per physics step", f"{1e6 / physics_per_s:.2f} us"),
        ("raw mj_step, stance step, in contact", f"{1e6 / contact_per_s:.2f} us"),
        ("raw mj_step, stance step, in flight", f"{1e6 / flight_per_s:.2f} us"),
        ("env time per physics step : raw in contact", f"{contact_per_s / physics_per_s:.2f}"),
        ("Hopper-v5 env steps/s (random actions)", f"{hopper_per_s:.0f}"),
        ("SlipHopper-v0 hops/s : Hopper-v5 steps/s", f"{hops_per_s / hopper_per_s:.4f}"),
        ("benchmark_step, SlipHopper-v0 steps/s (random actions)", f"{slip_step:.1f}"),
        ("benchmark_step, Hopper-v5 steps/s", f"{hopper_step:.0f}"),
    ]
    if args.compare_tree is not None:
        this_runs, other_runs = [], []
        for _ in range(args.repeats):  # alternately, each in a fresh process
            this_runs.append(hops_in_fresh_process(THIS_TREE, args.speed, args.hops))
            other_runs.append(hops_in_fresh_process(args.compare_tree.resolve(), args.speed, args.hops))
        this_hops, other_hops = statistics.median(this_runs), statistics.median(other_runs)
        rows += [
            ("this tree, hops/s in a fresh process", f"{this_hops:.1f}"),
            (f"{args.compare_tree.name}, hops/s in a fresh process", f"{other_hops:.1f}"),
            (f"this tree : {args.compare_tree.name}", f"{this_hops / other_hops:.2f}"),
        ]
    print(f"mujoco {mujoco.__version__}, gymnasium {gym.__version__}; medians of {args.repeats} interleaved "
          f"repeats{' (the trees alternately, each in a fresh process)' if args.compare_tree else ''}.\n")
    print("| figure | value |")
    print("|---|---|")
    for figure, value in rows:
        print(f"| {figure} | {value} |")


if __name__ == "__main__":
    main()
