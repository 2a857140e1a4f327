"""What one run is, what determines its outcome and what it produced: :class:`RunSpec`, its fingerprint, the log.

One *run* is one policy on one profile with one seed, from reset to the end of the profile (or a
fall). A cached run is reused only when its fingerprint (:func:`run_fingerprint`: everything that
determines the run) matches.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
from collections.abc import Iterable
from typing import Any

import numpy as np

from baselines.policies import PolicyConfig
from evaluation.shared.episode import LOG_COLUMNS
from evaluation.shared.fingerprint import fingerprint_parts


@dataclasses.dataclass(frozen=True)
class RunSpec:
    """One run: which policy, on which profile, with which seed, with which env overrides."""

    policy: str
    profile: str
    seed: int
    env_kwargs: tuple[tuple[str, Any], ...] = ()
    #: The analytic gains, resolved before the pool starts: a worker reads no config file.
    gains: PolicyConfig = dataclasses.field(default_factory=PolicyConfig)
    model_path: str | None = None
    #: :func:`run_fingerprint` of this spec ("" = not computed yet; :func:`run_all` fills it in).
    fingerprint: str = ""

    @property
    def key(self) -> str:
        """The run's file name stem; unique within one evaluation (not a cache key: see ``fingerprint``)."""
        return f"{self.profile}__{self.policy}__seed{self.seed}"

    @classmethod
    def from_key(cls, key: str) -> RunSpec:
        """The spec (policy, profile, seed; defaults otherwise) whose :attr:`key` is ``key``, e.g. a log's file
        name stem. Raises ``ValueError`` naming ``key`` if it is not ``PROFILE__POLICY__seedN``."""
        parts = key.split("__")
        if len(parts) != 3 or not parts[2].startswith("seed") or not parts[2][4:].isdigit():
            raise ValueError(f"run key {key!r} is not PROFILE__POLICY__seedN")
        profile, policy, seed = parts
        return cls(policy, profile, int(seed[4:]))


class StaleRunError(ValueError):
    """A cached run log was made by another configuration (its fingerprint differs)."""


@dataclasses.dataclass
class RunLog:
    """A finished run: its spec, its per-hop columns, and how it ended."""

    spec: RunSpec
    columns: dict[str, np.ndarray]
    termination: str | None

    @property
    def fell(self) -> bool:
        return self.termination is not None

    @property
    def hops(self) -> int:
        return int(self.columns["hop"].size)


def run_fingerprint(spec: RunSpec) -> str:
    """SHA-256 of everything that determines a run, so a changed input never reuses a cached run.

    Covers :func:`fingerprint_parts` (policy, gains, model, version, code), the resolved env config
    (YAML plus overrides), the profile's values, the seed and the log columns.
    """
    from slip_env.config import load_hopper_config
    from slip_env.profiles import make_profile

    parts = {
        **fingerprint_parts(spec.policy, spec.gains, spec.model_path),
        "env_config": dataclasses.asdict(load_hopper_config(None, dict(spec.env_kwargs))),
        "profile": [spec.profile, dataclasses.asdict(make_profile(spec.profile))],
        "seed": spec.seed,
        "columns": LOG_COLUMNS,
    }
    return hashlib.sha256(json.dumps(parts, sort_keys=True, default=repr).encode()).hexdigest()


def make_specs(
    policies: Iterable[str],
    profile: str,
    seeds: Iterable[int],
    env_kwargs: dict[str, Any] | None = None,
    gains: PolicyConfig | None = None,
    model_path: str | None = None,
) -> list[RunSpec]:
    """Every (policy, seed) pair on one profile, policy-major, each with its :func:`run_fingerprint`."""
    frozen = tuple(sorted((env_kwargs or {}).items()))
    gains = gains if gains is not None else PolicyConfig()
    specs = [RunSpec(p, profile, s, frozen, gains, model_path) for p in policies for s in seeds]
    return [dataclasses.replace(spec, fingerprint=run_fingerprint(spec)) for spec in specs]
