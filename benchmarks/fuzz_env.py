"""Fuzz ``SlipHopper-v0`` (and ``SlipHopperResidual-v0``) with random and malformed actions, resets and keywords.

    MUJOCO_GL=egl python benchmarks/fuzz_env.py N [--seed S] [--hang-s T]

Runs until N hops have been simulated. Every operation's outcome is counted as: ok, a named error (a
``ValueError`` whose message names the input), an *unnamed* error (another ``ValueError``), an
uncaught exception (anything else), a non-finite observation, or a hang (an operation over
``--hang-s`` wall seconds; one over 10x that is interrupted; the hop loop is compiled by one untimed hop
first). A clean run has 0 of the last four;
the exit status is 1 otherwise. The run is seeded, so a failure replays with the same ``--seed``.
"""

from __future__ import annotations

import argparse
import collections
import math
import re
import signal
import sys
import time
import traceback
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

import gymnasium as gym  # noqa: E402

import slip_env  # noqa: E402, F401
from slip_env.config import CONTROLLER_BOUNDS, ENV_BOUNDS, HOPPER_BOUNDS  # noqa: E402
from slip_env.episode import RESET_OPTIONS  # noqa: E402

BOUNDS = {**HOPPER_BOUNDS, **CONTROLLER_BOUNDS, **ENV_BOUNDS}
INTEGER_KEYS = {"max_hops", "render_fps", "render_width", "render_height"}
#: Words one of which a named error's message must contain (the input it is about).
NAMES = re.compile("|".join([*BOUNDS, "integrator", "action", "seed", "options", "speed_profile", *RESET_OPTIONS,
                             "stiffness", "touchdown_angle", "thigh_length_m", "leg_", "contact_timeconst_s",
                             "SlipHopperEnv option", "normalize_actions", "terrain_step_std_m", "terrain_model"]))

MALFORMED = [
    None, "1e4", "nan", b"x", True, False, np.bool_(True), 1 + 2j, np.complex128(1j), float("nan"), float("inf"),
    -float("inf"), 1e300, -1e300, [1.0], {"k": 1}, object(), np.array([1.0, 2.0]), (), -1, 0,
]


class HangError(Exception):
    """An operation ran past the hard limit."""


def _alarm(_signum: int, _frame: Any) -> None:
    raise HangError()


def random_kwargs(rng: np.random.Generator) -> dict[str, Any]:
    """1-3 constructor keywords: mostly in range (log-uniform), some out of range or malformed."""
    kwargs: dict[str, Any] = {}
    for name in rng.choice(sorted(BOUNDS), size=int(rng.integers(1, 4)), replace=False):
        low, high, _ = BOUNDS[name]
        roll = rng.random()
        if roll < 0.75:
            value = float(np.exp(rng.uniform(np.log(low), np.log(high)))) if low > 0 else float(rng.uniform(low, high))
        elif roll < 0.9:
            value = float(rng.choice([low - abs(low) * 0.5 - 1e-9, high * 2 + 1, -1e300, 1e300, 1e-12]))
        else:
            value = MALFORMED[int(rng.integers(len(MALFORMED)))]
        if name in INTEGER_KEYS and isinstance(value, float) and math.isfinite(value) and roll < 0.75:
            value = int(value)
        kwargs[str(name)] = value
    if rng.random() < 0.05:
        kwargs["stifness_max"] = 1.0  # an unknown key
    if rng.random() < 0.05:
        kwargs["integrator"] = str(rng.choice(["Euler", "RK4", "implicitfast", "leapfrog", ""]))
    if rng.random() < 0.25:  # the ground keywords: bumps or rolling ground, now and then malformed
        kwargs["terrain_step_std_m"] = (float(rng.uniform(0.0, 0.1)) if rng.random() < 0.9
                                        else MALFORMED[int(rng.integers(len(MALFORMED)))])
        kwargs["terrain_model"] = (str(rng.choice(["independent", "random_walk"])) if rng.random() < 0.9
                                   else ["", "walk", None, 1.0, True][int(rng.integers(5))])
    roll = rng.random()
    if roll < 0.25:
        kwargs["normalize_actions"] = True
    elif roll < 0.28:
        kwargs["normalize_actions"] = MALFORMED[int(rng.integers(len(MALFORMED)))]
    return kwargs


class WeirdProfile:
    """A user's profile returning the values it was given, one per hop (some malformed)."""

    def __init__(self, values: list[Any], num_hops: Any) -> None:
        self.values, self.num_hops = values, num_hops

    def target_speed(self, hop: int) -> Any:
        return self.values[hop % len(self.values)]


def random_ground(rng: np.random.Generator) -> Any:
    """A ``ground_heights_m`` reset option: mostly a valid sequence (curbs, stairs, rough), some malformed."""
    roll = rng.random()
    if roll < 0.8:
        heights = rng.uniform(-0.3, 0.3, size=int(rng.integers(1, 30)))
        return heights.tolist() if rng.random() < 0.5 else heights
    bad: list[Any] = [[], [float("nan")], ["0.1"], [0.31], [-1e300], np.zeros((2, 2)), "0.1", {"h": 0.1}, None,
                      [True], [1 + 1j], np.array(["a"]), 0.1]
    return bad[int(rng.integers(len(bad)))]


def random_reset(rng: np.random.Generator) -> dict[str, Any]:
    """``reset`` keyword arguments: valid options, extreme values, malformed types, custom profiles."""
    def speed() -> Any:
        roll = rng.random()
        if roll < 0.7:
            return float(rng.uniform(0, 12))
        if roll < 0.8:
            return np.float32(rng.uniform(0, 30))
        return MALFORMED[int(rng.integers(len(MALFORMED)))]

    options: dict[str, Any] = {}
    roll = rng.random()
    if roll < 0.4:
        options["target_speed"] = speed()
    elif roll < 0.6:
        values = [speed() if rng.random() < 0.2 else float(rng.uniform(0.5, 8)) for _ in range(3)]
        num_hops = int(rng.integers(1, 50)) if rng.random() < 0.8 else MALFORMED[int(rng.integers(len(MALFORMED)))]
        options["speed_profile"] = WeirdProfile(values, num_hops)
    if rng.random() < 0.3:
        options["initial_speed"] = speed()
    if rng.random() < 0.25:
        options["ground_heights_m"] = random_ground(rng)
    if rng.random() < 0.03:
        options["target_sped"] = 1.0
    seed: Any = int(rng.integers(0, 2**31))
    if rng.random() < 0.05:
        seed = MALFORMED[int(rng.integers(len(MALFORMED)))]
    return {"seed": seed, "options": options if options or rng.random() < 0.5 else None}


def random_action(rng: np.random.Generator, normalized: bool) -> Any:
    """Mostly a sane action, often out of bounds, sometimes malformed (types, shapes, non-finite).

    ``normalized``: the env takes [-1, 1]^2 actions (``normalize_actions=True`` or the residual env).
    """
    roll = rng.random()
    if roll < 0.6 and normalized:
        return rng.uniform(-1.2, 1.2, size=2).astype(np.float32)
    if roll < 0.6:
        return np.array([rng.uniform(3e3, 3e4), rng.uniform(0.1, 0.5)], dtype=np.float32)
    if roll < 0.85:
        return np.array([rng.uniform(-1e6, 1e7), rng.uniform(-3, 3)])
    choices = [
        {"k": 1}, ["1e4", "0.3"], [True, False], np.array([True, False]), np.array([1e4 + 1j, 0.3]),
        [1e4, 0.3 + 0j], np.array([1e4, 0.3], dtype=object), "action", None, [1e4], [1e4, 0.3, 1.0],
        [[1e4, 0.3]], [float("nan"), 0.3], [1e4, float("inf")], [1e300, -1e300], [np.float64(7e3), np.int64(0)],
        (7402, 0.34), [np.bool_(True), 0.3], np.zeros((2, 1)),
    ]
    return choices[int(rng.integers(len(choices)))]


def classify(exc: BaseException) -> str:
    if isinstance(exc, ValueError):
        return "named" if NAMES.search(str(exc)) else "unnamed"
    return "uncaught"


def warm_up() -> float:
    """Run one hop of the default env before the fuzz, untimed; returns its wall seconds.

    Why: the first hop of a process compiles the hop loop (numba, about 25 s without its on-disk cache),
    which the hang check would otherwise count against the first operation the fuzz draws.
    """
    started = time.perf_counter()
    env = gym.make("SlipHopper-v0")
    env.reset(seed=0)
    env.step((env.action_space.low + env.action_space.high) / 2)
    env.close()
    return time.perf_counter() - started


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("hops", type=int, help="stop after this many simulated hops")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--hang-s", type=float, default=5.0, help="an operation slower than this is a hang")
    args = parser.parse_args(argv)
    rng = np.random.default_rng(args.seed)
    signal.signal(signal.SIGALRM, _alarm)
    counts: collections.Counter[str] = collections.Counter()
    examples: dict[str, list[str]] = collections.defaultdict(list)
    env: gym.Env | None = None
    made: tuple[str, dict[str, Any]] | None = None
    needs_reset = True
    hops, hop_time, slowest = 0, 0.0, 0.0
    warm_up_s = warm_up()
    started = time.perf_counter()

    def record(kind: str, what: str, detail: str) -> None:
        counts[f"{what}:{kind}"] += 1
        if kind not in ("ok", "named") and len(examples[kind]) < 8:
            examples[kind].append(f"{what}: {detail}")

    while hops < args.hops:
        roll = rng.random()
        if env is None or roll < 0.04:
            what, call = "make", random_kwargs(rng)
            env_id = "SlipHopperResidual-v0" if rng.random() < 0.15 else "SlipHopper-v0"
        elif needs_reset or roll < 0.08:
            what, call = "reset", random_reset(rng)
        else:
            normalized = env is not None and bool(np.all(env.action_space.high <= 1.0))
            what, call = "step", random_action(rng, normalized)
        op_started = time.perf_counter()
        signal.setitimer(signal.ITIMER_REAL, 10 * args.hang_s)
        try:
            if what == "make":
                candidate = gym.make(env_id, **call)
                if env is not None:
                    env.close()
                env, needs_reset = candidate, True
                made = (env_id, call)  # named in a hang's report, so that it replays without the seed
                record("ok", what, "")
            elif what == "reset":
                observation, _ = env.reset(**call)
                needs_reset = False
                if not np.all(np.isfinite(observation)):
                    record("nonfinite", what, f"{call!r} -> {observation}")
                else:
                    record("ok", what, "")
            else:
                observation, reward, terminated, truncated, _ = env.step(call)
                hops += 1
                hop_time += time.perf_counter() - op_started
                needs_reset = terminated or truncated
                if not (np.all(np.isfinite(observation)) and math.isfinite(reward)):
                    record("nonfinite", what, f"{call!r} -> {observation}, {reward}")
                else:
                    record("ok", what, "")
        except HangError:
            record("hang", what, f"{call!r} interrupted after {10 * args.hang_s:g} s on {made!r}")
            needs_reset = True
        except Exception as exc:  # the point of a fuzzer: count every kind of failure
            kind = classify(exc)
            detail = f"{call!r} -> {type(exc).__name__}: {exc}"
            if kind == "uncaught":
                detail += "\n" + "".join(traceback.format_exception(exc)[-3:])
            record(kind, what, detail)
        finally:
            signal.setitimer(signal.ITIMER_REAL, 0)
        elapsed = time.perf_counter() - op_started
        slowest = max(slowest, elapsed)
        if elapsed > args.hang_s:
            record("hang", what, f"{call!r} took {elapsed:.1f} s on {made!r}")

    wall = time.perf_counter() - started
    totals = collections.Counter()
    for key, value in counts.items():
        totals[key.split(":")[1]] += value
    print(f"fuzz_env: {hops} hops, {sum(counts.values())} operations, seed {args.seed}, {wall:.1f} s wall")
    print(f"  per hop: {1e3 * hop_time / max(hops, 1):.1f} ms (100000 hops ~ {1e5 * wall / max(hops, 1) / 60:.0f} min)")
    print(f"  slowest operation: {slowest:.2f} s (after an untimed warm-up hop of {warm_up_s:.1f} s)")
    for key in sorted(counts):
        print(f"  {key:<20} {counts[key]}")
    for kind in ("uncaught", "unnamed", "nonfinite", "hang"):
        print(f"{kind}: {totals[kind]}")
        for example in examples[kind]:
            print(f"    {example}")
    return 1 if any(totals[k] for k in ("uncaught", "unnamed", "nonfinite", "hang")) else 0


if __name__ == "__main__":
    raise SystemExit(main())
