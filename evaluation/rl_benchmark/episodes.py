"""The benchmark's evaluation episodes: one policy (TMM or a trained model) on one profile from one seed,
reduced to the numbers the report needs, and the cache that keeps them across ``--resume``.

Only models the benchmark trained itself are loaded (from its own marked training folder): an SB3 zip
may carry pickled code, and these were created by this tool in this output folder.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
from pathlib import Path
from typing import Any

import numpy as np

from agents.callbacks import fallen_speed_error, missed_hops_errors
from evaluation.shared.fingerprint import fingerprint_parts
from slip_common.atomic_io import atomic_write_text


@dataclasses.dataclass(frozen=True)
class EpisodeTask:
    """``policy`` (a registry name) with ``model_path`` (None for TMM) on ``profile`` from ``reset(seed)``;
    ``action_set`` the ``predictive-sampling`` oracle's candidate set (None for every other policy);
    ``env_kwargs`` ``SlipHopperEnv`` keywords of the episode's env (none: the nominal robot on flat ground; the
    robust track's validation episode has its learners' ``training.eval_env``)."""

    policy: str
    model_path: str | None
    profile: str
    seed: int
    action_set: str | None = None
    env_kwargs: tuple[tuple[str, Any], ...] = ()

    def fingerprint(self) -> str:
        """SHA-256 of everything the episode depends on: policy, model file, code, profile, seed, action set, and
        the env keywords when any (an episode without them keeps the fingerprint it had before they existed)."""
        parts = {**fingerprint_parts(self.policy, None, self.model_path), "profile": self.profile, "seed": self.seed,
                 "action_set": self.action_set}
        if self.env_kwargs:
            parts["env_kwargs"] = [list(pair) for pair in self.env_kwargs]
        return hashlib.sha256(json.dumps(parts, sort_keys=True, default=repr).encode()).hexdigest()


@dataclasses.dataclass(frozen=True)
class EpisodeResult:
    """The episode's speed RMSE (m/s, over the whole profile: after a fall the robot counts as standing still,
    :func:`agents.callbacks.missed_hops_errors`, as on validation), its hops, whether it fell, and its mean
    mechanical cost of transport over the measured hops (:func:`evaluation.shared.metrics.load_metrics`)."""

    task: EpisodeTask
    fingerprint: str
    speed_rmse_m_per_s: float
    hops: int
    fell: bool
    cost_of_transport: float


def run_episode_task(task: EpisodeTask) -> EpisodeResult:
    """Make the env and the policy in this process and run the episode (what a backend worker runs)."""
    import gymnasium as gym

    import slip_env  # noqa: F401
    from baselines.registry import make_policy
    from evaluation.shared.episode import run_episode
    from evaluation.shared.metrics import load_metrics
    from slip_env.profiles import make_profile

    env = gym.make("SlipHopper-v0", **dict(task.env_kwargs))
    profile = make_profile(task.profile)
    try:
        options = {"action_set": task.action_set} if task.action_set is not None else {}
        policy = make_policy(task.policy, env, model_path=task.model_path, **options)
        columns, termination = run_episode(env, policy, profile, task.seed)
    finally:
        env.close()
    hops = int(columns["hop"].size)
    errors = [fallen_speed_error(f, t) for f, t in zip(columns["forward_speed"], columns["target_speed"], strict=True)]
    errors += missed_hops_errors(profile, hops)
    rmse = float(np.sqrt(np.mean(np.square(errors))))
    cost = load_metrics(columns)["cost_of_transport"]
    return EpisodeResult(task, task.fingerprint(), rmse, hops, termination is not None, cost)


class EpisodeCache:
    """Finished episodes by fingerprint, in one JSON file of the training folder (rewritten whole on each add)."""

    def __init__(self, path: Path) -> None:
        self.path = path
        self._entries: dict[str, dict] = {}
        if path.is_file():
            try:
                self._entries = json.loads(path.read_text())
            except json.JSONDecodeError:
                self._entries = {}

    def get(self, task: EpisodeTask, fingerprint: str) -> EpisodeResult | None:
        entry = self._entries.get(fingerprint)
        if entry is None:
            return None
        return EpisodeResult(task, fingerprint, float(entry["speed_rmse_m_per_s"]), int(entry["hops"]),
                             bool(entry["fell"]), float(entry["cost_of_transport"]))

    def add(self, result: EpisodeResult) -> None:
        self._entries[result.fingerprint] = {
            "speed_rmse_m_per_s": result.speed_rmse_m_per_s, "hops": result.hops, "fell": result.fell,
            "cost_of_transport": result.cost_of_transport,
            "task": dataclasses.asdict(result.task),
        }
        atomic_write_text(self.path, json.dumps(self._entries, indent=1, sort_keys=True) + "\n")

