"""What one run is and what determines its outcome: :class:`RunSpec`, its fingerprint and the log schema.

One *run* is one policy on one profile with one seed, from reset to the end of the profile (or a
fall). A cached run is reused only when its fingerprint (:func:`run_fingerprint`: everything that
determines the run) matches.
"""

from __future__ import annotations

import dataclasses
import functools
import hashlib
import json
from collections.abc import Iterable
from pathlib import Path
from typing import Any

from baselines.policies import PolicyConfig

#: The per-hop columns of a log, in CSV order. Angles in rad, times in s, speeds in m/s.
LOG_COLUMNS: tuple[str, ...] = (
    "hop",
    "time",
    "target_speed",
    "forward_speed",
    "apex_height",
    "stiffness",
    "commanded_touchdown_angle",
    "touchdown_angle",
    "liftoff_angle",
    "sweep_angle",
    "asymmetry",
    "theta_max",
    "stance_time",
    "desired_stance_time",
    "touchdown_vertical_speed",
    "max_compression",
    "peak_leg_force",
    "contact_dropouts",
    "foot_slip",
    "reward",
    "action_clipped",
)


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


class StaleRunError(ValueError):
    """A cached run log was made by another configuration (its fingerprint differs)."""


def _file_digest(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


@functools.lru_cache(maxsize=1)
def _code_digest() -> str:
    """Digest of the project's source and assets: a code change must never reuse an old run."""
    root = Path(__file__).resolve().parent.parent
    digest = hashlib.sha256()
    for package in ("slip_common", "slip_model", "slip_env", "baselines", "agents", "evaluation"):
        for path in sorted((root / package).rglob("*")):
            if path.is_file() and path.suffix in (".py", ".xml", ".yaml") and "__pycache__" not in path.parts:
                digest.update(str(path.relative_to(root)).encode() + b"\0" + path.read_bytes())
    return digest.hexdigest()


def _package_version() -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("slip-hopper")
    except PackageNotFoundError:
        return "unknown"


def fingerprint_parts(policy: str, gains: PolicyConfig | None = None, model_path: str | None = None) -> dict:
    """What a run's outcome depends on besides its env, profile and seed (for cache fingerprints).

    The policy name and its resolved gains, the model file (and the residual config beside it) for a
    learned policy, the package version and a digest of the project's source code.
    """
    from baselines.registry import LEARNED_POLICIES

    model: dict[str, str] | None = None
    if policy in LEARNED_POLICIES:
        from agents.residual_policy import shipped_model_path

        path = Path(model_path) if model_path else shipped_model_path()
        sidecar = path.with_suffix(".yaml")
        model = {
            "zip": _file_digest(path) if path.is_file() else "missing",
            "yaml": _file_digest(sidecar) if sidecar.is_file() else "none",
        }
    return {
        "policy": policy,
        "policy_config": dataclasses.asdict(gains if gains is not None else PolicyConfig()),
        "model": model,
        "version": _package_version(),
        "code": _code_digest(),
    }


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
