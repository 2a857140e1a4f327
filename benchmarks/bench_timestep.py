"""Accuracy per unit of compute of candidate integrators and stance steps.

For each candidate (integrator, stance step, contact time constant = 2 x step, MuJoCo's floor),
prints the physics check of ``tests/test_env_physics.py`` (worst stance-time error and liftoff-angle
error against the exact SLIP integrator over its 1-15 m/s x 10-35 deg grid; limits 1 % and 0.5 deg)
and the env under TMM at ``--speed`` m/s (hops/s, physics steps per hop, landed-angle error and
contact dropouts over ``--hops`` hops). Candidates run back to back in one process, so the hops/s
column compares like with like. The output is a Markdown table::

    python benchmarks/bench_timestep.py [--speed 15] [--hops 8]
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
from baselines.registry import make_policy  # noqa: E402
from slip_env.config import HopperConfig  # noqa: E402
from slip_env.hopper import SlipHopperEnv  # noqa: E402
from slip_env.physics_check import check_against_exact, physics_check_cases  # noqa: E402
from slip_env.profiles import ConstantProfile  # noqa: E402

#: (integrator, stance step s); the contact time constant is 2 x the step (MuJoCo clamps it there).
CANDIDATES = (
    ("Euler", 5e-5),
    ("Euler", 1e-4),
    ("Euler", 2e-4),
    ("implicitfast", 2e-4),
    ("RK4", 2e-4),
    ("RK4", 5e-4),
    ("implicitfast", 5e-4),
)


def env_figures(overrides: dict, speed: float, hops: int) -> tuple[float, float, float, int, str | None]:
    """(hops/s, steps/hop, max landed-angle error deg, dropouts, termination) under TMM at ``speed``."""
    env = SlipHopperEnv(**overrides)
    policy = make_policy("tmm", env)
    obs, _ = env.reset(seed=0, options={"speed_profile": ConstantProfile(speed), "initial_speed": speed})
    errors, dropouts, termination, done = [], 0, None, 0
    steps_before, start = env.sim.physics_steps, time.perf_counter()
    for _ in range(hops):
        action, _ = policy.predict(obs)
        obs, _, terminated, _, info = env.step(action)
        done += 1
        if terminated:
            termination = info["termination"]
            break
        errors.append(abs(math.degrees(info["touchdown_angle"] - info["commanded_touchdown_angle"])))
        dropouts += info["contact_dropouts"]
    elapsed = time.perf_counter() - start
    worst = max(errors) if errors else math.nan
    return done / elapsed, (env.sim.physics_steps - steps_before) / done, worst, dropouts, termination


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--speed", type=float, default=15.0)
    parser.add_argument("--hops", type=int, default=8)
    args = parser.parse_args()
    cases = physics_check_cases()
    defaults = HopperConfig()
    shipped = (defaults.integrator, defaults.timestep_s)
    print(f"Physics check over {len(cases)} cases (limits 1 % and 0.5 deg); env: TMM at {args.speed:g} m/s for "
          f"{args.hops} hops, candidates back to back in one process.\n")
    print(f"| integrator | stance step | stance-time err | liftoff-angle err | check (1 %, 0.5 deg) | hops/s at "
          f"{args.speed:g} m/s | physics steps per hop | landed-angle err, max | contact dropouts | end |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for integrator, step in CANDIDATES:
        overrides = {"integrator": integrator, "timestep_s": step, "contact_timeconst_s": 2 * step}
        hopper = dataclasses.replace(defaults, **overrides)
        worst_time = worst_angle = 0.0
        for speed, angle_deg in cases:
            time_error, angle_error_deg = check_against_exact(speed, angle_deg, hopper)
            worst_time, worst_angle = max(worst_time, time_error), max(worst_angle, angle_error_deg)
        verdict = "pass" if worst_time <= 0.01 and worst_angle <= 0.5 else "fail"
        rate, steps, landed, dropouts, end = env_figures(overrides, args.speed, args.hops)
        landed_text = f"{landed:.2f} deg" if math.isfinite(landed) else "n/a"
        name = f"{integrator} (shipped)" if (integrator, step) == shipped else integrator
        print(f"| {name} | {step * 1e6:g} us | {100 * worst_time:.2f} % | {worst_angle:.2f} deg | {verdict} | "
              f"{rate:.1f} | {steps:.0f} | {landed_text} | {dropouts} | {end or 'ok'} |", flush=True)

if __name__ == "__main__":
    main()
