"""Falls on rough ground the policies cannot see: bumps (``terrain_model: independent``) or rolling ground
(``random_walk``), per policy and ground std, pooled over target speeds and seeds, with the fall causes.

    python benchmarks/rough_ground.py                                   # bumps of 1, 2, 4, 8 cm std
    python benchmarks/rough_ground.py --model random_walk --stds-cm 1,2,4
    python benchmarks/rough_ground.py --env-kwargs '{"retraction_late_speed_ratio": 0.25}'
    python benchmarks/rough_ground.py --policies tmm --speeds 13 --stds-cm 2 --seeds 50 --first-seed 300 --hops 30

A std of 0 runs flat ground (other disturbances through ``--env-kwargs``). Beside the falls it prints the 5th /
50th / 95th percentile of the settled apex heights (the apexes after hop 8 of the runs that held, in m).

The runs are those of the robustness benchmark's ground cells (``slip-bench robustness``: 3, 6, 9, 12 m/s,
seeds 0-5, 12 hops), for a quick comparison of controller settings without its other families.
"""

from __future__ import annotations

import argparse
import collections
import json
import time

import numpy as np
from constant_speed_runs import add_run_options, constant_speed_run, run_pool

#: Apexes before this hop are the run's start (left out of the settled apex percentiles).
SETTLED_FROM_HOP = 8


def run_one(job: tuple[str, float, float, str, int, int, dict]) -> tuple[str, float, str | None, list[float]]:
    """``(policy, std m, termination or None, apex heights m)`` of one run."""
    policy_name, speed, std, model, seed, hops, env_kwargs = job
    ground = dict(terrain_step_std_m=std, terrain_model=model, **env_kwargs)
    _, termination, hop_infos = constant_speed_run(policy_name, speed, seed, hops, ground)
    apexes = [float(hop["apex_height"]) for hop in hop_infos]
    return policy_name, std, termination, apexes


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--policies", default="tmm,hmm,numerical,table")
    parser.add_argument("--model", default="independent", choices=["independent", "random_walk"])
    parser.add_argument("--stds-cm", default="1,2,4,8")
    add_run_options(parser, speeds="3,6,9,12", speeds_help="target speeds, m/s", seeds=6, first_seed=0, hops=12)
    parser.add_argument("--env-kwargs", default="{}", help='SlipHopperEnv keywords of every run, as JSON: \'{"k": v}\'')
    args = parser.parse_args()
    policies = args.policies.split(",")
    stds = [float(s) / 100.0 for s in args.stds_cm.split(",")]
    speeds = [float(s) for s in args.speeds.split(",")]
    env_kwargs = json.loads(args.env_kwargs)
    jobs = [(p, s, std, args.model, seed, args.hops, env_kwargs)
            for p in policies for s in speeds for std in stds
            for seed in range(args.first_seed, args.first_seed + args.seeds)]
    started = time.perf_counter()
    results = run_pool(run_one, jobs, args.workers, chunksize=4)
    runs = len(speeds) * args.seeds
    print(f"falls of {runs} runs ({len(speeds)} speeds x {args.seeds} seeds, {args.hops} hops), {args.model} ground, "
          f"env {env_kwargs}")
    print("| policy | " + " | ".join(f"{s * 100:g} cm" for s in stds) + " |")
    print("|---|" + "---|" * len(stds))
    for policy in policies:
        falls = [sum(1 for p, s, t, _ in results if p == policy and s == std and t) for std in stds]
        print(f"| {policy} | " + " | ".join(str(n) for n in falls) + " |")
    print("settled apex (m), 5th / 50th / 95th percentile of the runs that held:")
    for policy in policies:
        cells = []
        for std in stds:
            settled = [a for p, s, t, apexes in results if p == policy and s == std and not t
                       for a in apexes[SETTLED_FROM_HOP:]]
            cells.append("/".join(f"{q:.2f}" for q in np.percentile(settled, [5, 50, 95])) if settled else "-")
        print(f"| {policy} | " + " | ".join(cells) + " |")
    causes = collections.Counter((s, t) for _, s, t, _ in results if t)
    print("falls by cause:", ", ".join(f"{s * 100:g} cm {t}: {n}" for (s, t), n in sorted(causes.items())) or "none")
    print(f"{len(jobs)} runs in {time.perf_counter() - started:.0f} s")


if __name__ == "__main__":
    main()
