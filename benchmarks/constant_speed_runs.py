"""What ``apex_hold.py`` and ``rough_ground.py`` share: their common options, one seeded run of a policy at a
constant target speed, and the pool that runs them.

Not a script: the two import it as a sibling module (``python benchmarks/NAME.py`` puts ``benchmarks/`` first on
``sys.path``).
"""

from __future__ import annotations

import argparse
import multiprocessing
from collections.abc import Callable, Sequence
from typing import Any


def add_run_options(parser: argparse.ArgumentParser, *, speeds: str, speeds_help: str, seeds: int, first_seed: int,
                    hops: int) -> None:
    """``--speeds`` (comma-separated, m/s), ``--seeds``, ``--first-seed``, ``--hops`` with these defaults, and
    ``--workers`` (default 2)."""
    parser.add_argument("--speeds", default=speeds, help=speeds_help)
    parser.add_argument("--seeds", type=int, default=seeds)
    parser.add_argument("--first-seed", type=int, default=first_seed)
    parser.add_argument("--hops", type=int, default=hops)
    parser.add_argument("--workers", type=int, default=2)


def constant_speed_run(policy_name: str, speed: float, seed: int, hops: int,
                       env_kwargs: dict[str, Any]) -> tuple[Any, str | None, list[dict[str, Any]]]:
    """One run of ``policy_name`` on ``SlipHopper-v0(**env_kwargs)`` from ``seed`` at the constant target ``speed``
    (m/s) for at most ``hops`` hops: ``(the env's config, the termination or None, each hop's info)``
    (``info["apex_height"]`` in m, ``info["touchdown_timing_error_s"]``, ...; plain Python values)."""
    import gymnasium as gym

    import slip_env  # noqa: F401
    from baselines.registry import make_policy
    from baselines.rollout import play
    from slip_env.profiles import ConstantProfile

    env = gym.make("SlipHopper-v0", **env_kwargs)
    policy = make_policy(policy_name, env)
    hops_made = list(play(env, policy, seed, {"speed_profile": ConstantProfile(speed, hops)}))
    config = env.unwrapped.config
    env.close()
    last = hops_made[-1]
    return config, last.info["termination"] if last.terminated else None, [hop.info for hop in hops_made]


def run_pool(run_one: Callable[[Any], Any], jobs: Sequence[Any], workers: int, chunksize: int) -> list[Any]:
    """``run_one`` of every job, in order, on ``workers`` spawned processes."""
    with multiprocessing.get_context("spawn").Pool(workers) as pool:
        return pool.map(run_one, jobs, chunksize=chunksize)
