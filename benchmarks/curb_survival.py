"""The largest unseen curb each policy survives, per target speed: a persistent step of the floor.

Each run holds a constant target speed from ``reset(seed)``; the floor is the nominal one under the first
``--curb-landing - 1`` landings and moves by ``H`` under landing ``--curb-landing`` and every one after
(``reset(options={"ground_heights_m": ...})``), unseen by the policy. A run survives when it makes all
``--hops`` hops without a termination. For each policy, speed and direction the largest height of the grid
survived together with every lower one is printed, with the fall causes of the runs that fell.

    python benchmarks/curb_survival.py                      # TMM, HMM, numerical, table at 3, 6, 9, 12 m/s
    python benchmarks/curb_survival.py --json out.json      # also the table as JSON

Run it in another checkout (``PYTHONPATH=OTHER_TREE python benchmarks/curb_survival.py``) for a before and after.
"""

from __future__ import annotations

import argparse
import json
import multiprocessing
import time
from collections import Counter

HEIGHTS_M = (0.01, 0.02, 0.03, 0.045, 0.06, 0.09, 0.12, 0.15)


def run_one(job: tuple[str, float, float, int, int, int, dict]) -> tuple[str, float, float, str | None, int]:
    """``(policy, speed, step m (signed), termination or None, hops made)`` of one run."""
    policy_name, speed, step_m, seed, hops, curb_landing, env_kwargs = job
    import gymnasium as gym

    import slip_env  # noqa: F401
    from baselines.registry import make_policy
    from baselines.rollout import play
    from slip_env.profiles import ConstantProfile

    env = gym.make("SlipHopper-v0", max_hops=hops, **env_kwargs)
    policy = make_policy(policy_name, env)
    options = {"speed_profile": ConstantProfile(speed, hops), "ground_heights_m": [0.0] * (curb_landing - 1) + [step_m]}
    hops_made = list(play(env, policy, seed, options, max_hops=hops))
    env.close()
    made = len(hops_made)
    termination = str(hops_made[-1].info["termination"]) if hops_made[-1].terminated else None
    return policy_name, speed, step_m, termination, made


def largest_survived(outcomes: dict[float, str | None]) -> float:
    """The largest height (m) survived together with every lower one of the grid; 0 if the lowest fell."""
    largest = 0.0
    for height in sorted(outcomes):
        if outcomes[height] is not None:
            break
        largest = height
    return largest


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--policies", default="tmm,hmm,numerical,table")
    parser.add_argument("--speeds", default="3,6,9,12", help="target speeds, m/s")
    parser.add_argument("--heights-cm", default=",".join(f"{h * 100:g}" for h in HEIGHTS_M))
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--hops", type=int, default=24, help="hops per run")
    parser.add_argument("--curb-landing", type=int, default=9, help="the first landing on the moved floor")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--json", default=None, help="also write the table here")
    parser.add_argument("--env-kwargs", default="{}", help='SlipHopperEnv keywords of every run, as JSON: \'{"k": v}\'')
    args = parser.parse_args()
    policies = args.policies.split(",")
    speeds = [float(s) for s in args.speeds.split(",")]
    heights = [float(h) / 100.0 for h in args.heights_cm.split(",")]
    env_kwargs = json.loads(args.env_kwargs)
    jobs = [(p, s, sign * h, args.seed, args.hops, args.curb_landing, env_kwargs)
            for p in policies for s in speeds for sign in (-1.0, 1.0) for h in heights]
    started = time.perf_counter()
    with multiprocessing.get_context("spawn").Pool(args.workers) as pool:
        results = pool.map(run_one, jobs, chunksize=1)
    wall = time.perf_counter() - started
    table: dict[str, dict[str, dict[str, float]]] = {}
    causes: Counter[tuple[str, str]] = Counter()
    for policy in policies:
        table[policy] = {}
        for speed in speeds:
            cell = {}
            for direction, sign in (("down", -1.0), ("up", 1.0)):
                outcomes = {abs(step): term for (p, s, step, term, _) in results
                            if p == policy and s == speed and step * sign > 0}
                cell[direction] = largest_survived(outcomes)
                for term in outcomes.values():
                    if term is not None:
                        causes[(policy, term)] += 1
            table[policy][f"{speed:g}"] = cell
    print(f"largest curb survived (cm), down / up, seed {args.seed}, {args.hops} hops, curb under landing "
          f"{args.curb_landing}; grid {args.heights_cm} cm; env {env_kwargs}")
    print("| policy | " + " | ".join(f"{s:g} m/s" for s in speeds) + " |")
    print("|---|" + "---|" * len(speeds))
    for policy in policies:
        cells = [f"{table[policy][f'{s:g}']['down'] * 100:g} / {table[policy][f'{s:g}']['up'] * 100:g}" for s in speeds]
        print(f"| {policy} | " + " | ".join(cells) + " |")
    print("falls by cause:", ", ".join(f"{p} {t}: {n}" for (p, t), n in sorted(causes.items())) or "none")
    print(f"{len(jobs)} runs in {wall:.0f} s")
    if args.json:
        with open(args.json, "w") as handle:
            json.dump({"env_kwargs": env_kwargs, "seed": args.seed, "hops": args.hops,
                       "curb_landing": args.curb_landing,
                       "heights_m": heights, "largest_survived_m": table,
                       "runs": [list(r) for r in results]}, handle, indent=1)


if __name__ == "__main__":
    main()
