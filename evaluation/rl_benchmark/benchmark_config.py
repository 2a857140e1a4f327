"""``configs/rl_benchmark.yaml``: which learners, how many seeds, the budget in hops, the test and the statistics.

Two sections of the same keys: ``rl_benchmark`` (the default run) and ``quick`` (``--quick``: a first try
in minutes; omitted keys take the ``rl_benchmark`` values). A learner ``NAME`` is trained with
``NAME``'s config in the same folder (``ppo-residual`` -> ``ppo_residual.yaml``), whose
``learner`` section must say that name, with ``ppo.total_timesteps``, ``training.eval_every_steps`` and
``training.checkpoint_every_steps`` set from here for every learner (the same budget and curve points)
and ``training.max_wall_time_s`` as a safety net only.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any

from slip_common.config import ConfigError, check_sections, from_mapping, load_yaml, require
from slip_model.params import Flag, Integer, Real, Text, parameters

SECTIONS = ("rl_benchmark", "quick")
BACKENDS = ("local", "ray")
TEST_PROFILES = ("paper", "ultra", "braking")


@parameters
class BenchmarkConfig:
    """One benchmark run: ``seeds`` seeds (from each learner's ``ppo.seed``) of every learner, ``total_timesteps``
    hops each, evaluated on ``profiles`` x ``test_seeds``; CIs from ``bootstrap_samples`` stratified-bootstrap
    samples (seeded by ``bootstrap_seed``)."""

    learners: tuple[Text, ...] = ("ppo-residual", "ppo-scratch", "sac-residual")
    seeds: Integer = 5
    total_timesteps: Integer = 6144
    eval_every_steps: Integer = 1024
    max_wall_time_s: Real = 3600.0
    profiles: tuple[Text, ...] = TEST_PROFILES
    test_seeds: tuple[Integer, ...] = (0, 1, 2)
    bootstrap_samples: Integer = 2000
    bootstrap_seed: Integer = 0
    backend: Text = "local"
    ray_address: Text | None = None
    workers: Integer = 2
    #: Evaluate each learner's shipped model (``ppo-residual``: ``agents/pretrained/ppo_residual.zip``, checked
    #: by its hash) on the same test episodes and say where it sits in that learner's spread.
    place_shipped: Flag = True
    #: The ``predictive-sampling`` oracle's candidate sets run on the same test episodes (one-hop horizon);
    #: the first is the reference of every policy's headroom. Empty (the default; ``configs/rl_benchmark.yaml``
    #: names both sets): no oracle, since its episodes take minutes each.
    oracle_action_sets: tuple[Text, ...] = ()
    #: Analytic policies run on the same test episodes for the headroom table (TMM is always run).
    analytic_policies: tuple[Text, ...] = ("hmm", "numerical", "table")

    def __post_init__(self) -> None:
        require(len(self.learners) >= 1, "learners must name at least one learner")
        require(len(set(self.learners)) == len(self.learners), "learners must not repeat a name")
        require(self.seeds >= 2, "seeds must be >= 2 (an interval needs more than one run)")
        require(self.total_timesteps >= 1, "total_timesteps must be >= 1")
        require(1 <= self.eval_every_steps <= self.total_timesteps, "eval_every_steps must be in [1, total_timesteps]")
        require(self.max_wall_time_s > 0, "max_wall_time_s must be > 0")
        unknown = [p for p in self.profiles if p not in TEST_PROFILES]
        require(not unknown and len(self.profiles) >= 1,
                f"profiles must be among {', '.join(TEST_PROFILES)} (the test profiles), got {list(self.profiles)}")
        require(len(self.test_seeds) >= 1 and all(s >= 0 for s in self.test_seeds), "test_seeds must be seeds >= 0")
        require(self.bootstrap_samples >= 100, "bootstrap_samples must be >= 100")
        require(self.backend in BACKENDS, f"backend must be one of {', '.join(BACKENDS)}")
        require(self.workers >= 1, "workers must be >= 1")
        from baselines.policies import POLICIES
        from baselines.predictive_sampling import ACTION_SETS

        require(all(p in POLICIES and p != "tmm" for p in self.analytic_policies),
                f"analytic_policies must be among {', '.join(p for p in POLICIES if p != 'tmm')} (TMM always "
                f"runs), got {list(self.analytic_policies)}")

        unknown_sets = [a for a in self.oracle_action_sets if a not in ACTION_SETS]
        require(not unknown_sets and len(set(self.oracle_action_sets)) == len(self.oracle_action_sets),
                f"oracle_action_sets must be distinct names among {', '.join(ACTION_SETS)}, "
                f"got {list(self.oracle_action_sets)}")


def load_benchmark_config(path: str | Path, quick: bool = False) -> BenchmarkConfig:
    """The ``rl_benchmark`` section of ``path``, or with ``quick`` that section updated by ``quick``'s keys.

    Raises ConfigError naming the file and the key (an unknown section or key, a bad value).
    """
    check_sections(path, SECTIONS)
    data: dict[str, Any] = load_yaml(path)
    base = from_mapping(BenchmarkConfig, data.get("rl_benchmark") or {}, str(path), ("rl_benchmark",))
    if not quick:
        return base
    if not data.get("quick"):
        raise ConfigError(f"{path}: --quick needs a quick section")
    merged = {**{f.name: getattr(base, f.name) for f in dataclasses.fields(base)}, **data["quick"]}
    unknown = set(data["quick"]) - {f.name for f in dataclasses.fields(base)}
    if unknown:
        raise ConfigError(f"{path}: quick: unknown key(s) {', '.join(map(repr, sorted(unknown)))}")
    return from_mapping(BenchmarkConfig, merged, str(path), ("quick",))


def learner_config_path(benchmark_path: str | Path, learner: str) -> Path:
    """The training config of ``learner``: ``<name with _>.yaml`` beside the benchmark config."""
    return Path(benchmark_path).parent / f"{learner.replace('-', '_')}.yaml"
