"""Falls and the apex held, per policy and constant target speed: the settled apex heights (after hop 8, of
the runs that held) as a fraction of the target ``h*(v)`` (``slip_env.apex_target``), 5th / 50th / 95th
percentile, and the fall causes.

    python benchmarks/apex_hold.py                                          # TMM, flat, 1-15 m/s
    python benchmarks/apex_hold.py --policies tmm,hmm --speeds 13,15 --seeds 40 --first-seed 2000 \\
        --env '{"terrain_step_std_m": 0.02}'

``--env`` takes ``SlipHopperEnv`` keywords as JSON (the ground, other disturbances, controller keys).
``--by-timing`` adds a table of the settled hops of the runs that held, by the touchdown's timing error (early,
on time, late by more than :data:`TIMING_BAND_S`): their apex / target, the landed touchdown angle and its
offset from the commanded one, and the share of stances whose push reached ``thrust_max_n`` (why a mistimed
landing misses its apex).
"""

from __future__ import annotations

import argparse
import collections
import json
import time

import numpy as np
from constant_speed_runs import add_run_options, constant_speed_run, run_pool

#: Apexes before this hop are the run's start (left out of the settled percentiles).
SETTLED_FROM_HOP = 8
#: A touchdown more than this early or late (s) is counted as mistimed in ``--by-timing``: about a third of the
#: timing error that 2 cm of unseen floor causes at 13 m/s.
TIMING_BAND_S = 0.003


def run_one(job: tuple[str, float, int, int, dict]) -> tuple[str, float, str | None, list[tuple[float, ...]]]:
    """``(policy, speed m/s, termination or None, hops)`` of one run; a hop is ``(apex / target, touchdown timing
    error s, landed touchdown angle rad, landed less commanded angle rad, push at its limit 0/1)``."""
    policy_name, speed, seed, hops, env_kwargs = job
    from slip_env.apex_target import apex_height_target_m

    config, termination, hop_infos = constant_speed_run(policy_name, speed, seed, hops, env_kwargs)
    target_m = apex_height_target_m(config.env, config.hopper, speed)
    thrust_limit_n = config.controller.thrust_max_n
    return policy_name, speed, termination, [
        (hop["apex_height"] / target_m, hop["touchdown_timing_error_s"], hop["touchdown_angle"],
         hop["touchdown_angle"] - hop["commanded_touchdown_angle"],
         float(hop["thrust_force"] >= 0.999 * thrust_limit_n))
        for hop in hop_infos
    ]


def settled_hops(runs: list) -> list[tuple[float, ...]]:
    """The hops from :data:`SETTLED_FROM_HOP` on of the runs (``run_one``'s results) that held."""
    return [hop for run in runs if not run[2] for hop in run[3][SETTLED_FROM_HOP:]]


def print_by_timing(results: list, policies: list[str], speeds: list[float]) -> None:
    """The ``--by-timing`` table (see the module's docstring)."""
    print("| policy | speed (m/s) | touchdown | hops | apex / target, p5 / p50 / p95 | landed angle, median (deg) "
          "| landed - commanded, median (deg) | push at its limit |")
    print("|---|---|---|---|---|---|---|---|")
    bands = {"early": lambda t: t < -TIMING_BAND_S, "on time": lambda t: abs(t) <= TIMING_BAND_S,
             "late": lambda t: t > TIMING_BAND_S}
    for policy in policies:
        for speed in speeds:
            settled = settled_hops([r for r in results if r[0] == policy and r[1] == speed])
            for band, within in bands.items():
                hops = np.array([hop for hop in settled if within(hop[1])]).reshape(-1, 5)
                if not len(hops):
                    continue
                apex = " / ".join(f"{q:.3f}" for q in np.percentile(hops[:, 0], [5, 50, 95]))
                print(f"| {policy} | {speed:g} | {band} | {len(hops)} | {apex} | "
                      f"{np.degrees(np.median(hops[:, 2])):.1f} | {np.degrees(np.median(hops[:, 3])):+.1f} | "
                      f"{hops[:, 4].mean():.0%} |")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--policies", default="tmm")
    add_run_options(parser, speeds="1,3,5,7,9,11,13,15", speeds_help="constant target speeds, m/s", seeds=4,
                    first_seed=300, hops=30)
    parser.add_argument("--env", default="{}", help='SlipHopperEnv keywords of every run, as JSON: \'{"k": v}\'')
    parser.add_argument("--by-timing", action="store_true", help="add the settled hops by touchdown timing")
    args = parser.parse_args()
    policies = args.policies.split(",")
    speeds = [float(s) for s in args.speeds.split(",")]
    env_kwargs = json.loads(args.env)
    jobs = [(p, s, seed, args.hops, env_kwargs) for p in policies for s in speeds
            for seed in range(args.first_seed, args.first_seed + args.seeds)]
    started = time.perf_counter()
    results = run_pool(run_one, jobs, args.workers, chunksize=2)
    print(f"env {env_kwargs}; seeds {args.first_seed}-{args.first_seed + args.seeds - 1}, {args.hops} hops")
    print("| policy | speed (m/s) | falls | causes | settled apex / target, p5 / p50 / p95 |")
    print("|---|---|---|---|---|")
    for policy in policies:
        for speed in speeds:
            rows = [r for r in results if r[0] == policy and r[1] == speed]
            causes = collections.Counter(r[2] for r in rows if r[2])
            settled = [hop[0] for hop in settled_hops(rows)]
            cells = " / ".join(f"{q:.3f}" for q in np.percentile(settled, [5, 50, 95])) if settled else "-"
            print(f"| {policy} | {speed:g} | {sum(causes.values())} of {len(rows)} | "
                  f"{', '.join(f'{k} {n}' for k, n in sorted(causes.items())) or '-'} | {cells} |")
    if args.by_timing:
        print_by_timing(results, policies, speeds)
    print(f"{len(jobs)} runs in {time.perf_counter() - started:.0f} s")


if __name__ == "__main__":
    main()
