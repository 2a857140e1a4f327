"""What a policy's outcome depends on besides its env, speeds and seed: the part of every job's cache fingerprint.

A run (:mod:`evaluation.runs`) and a sweep cell (:mod:`evaluation.sweep`) are reused from a cache only
when everything that determines them is unchanged; this is the part they share (the policy, its gains,
its model file, the package version and the source code), so a code change never reuses an old result.
"""

from __future__ import annotations

import dataclasses
import functools
import hashlib
import json
from pathlib import Path

from baselines.policies import PolicyConfig

#: The checkout (or install) root: the parent of the ``evaluation`` package.
_ROOT = Path(__file__).resolve().parents[2]


def _file_digest(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


@functools.lru_cache(maxsize=1)
def _code_digest() -> str:
    """Digest of the project's source and assets: a code change must never reuse an old run."""
    digest = hashlib.sha256()
    for package in ("slip_common", "slip_model", "slip_env", "baselines", "agents", "evaluation"):
        for path in sorted((_ROOT / package).rglob("*")):
            if path.is_file() and path.suffix in (".py", ".xml", ".yaml") and "__pycache__" not in path.parts:
                digest.update(str(path.relative_to(_ROOT)).encode() + b"\0" + path.read_bytes())
    return digest.hexdigest()


def _package_version() -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("slip-hopper")
    except PackageNotFoundError:
        return "unknown"


def fingerprint_parts(policy: str, gains: PolicyConfig | None = None, model_path: str | None = None) -> dict:
    """What a run's (or a sweep cell's) outcome depends on besides its env, speeds and seed (for cache fingerprints).

    The policy name and its resolved gains, the model file (and the residual config beside it) for a
    learned policy, the package version and a digest of the project's source code.
    """
    from baselines.registry import LEARNED_POLICIES

    model: dict[str, str] | None = None
    if policy in LEARNED_POLICIES:
        from agents.residual_policy import SHIPPED_MODELS, shipped_model_path

        path = Path(model_path) if model_path else shipped_model_path(policy if policy in SHIPPED_MODELS
                                                                      else "ppo-residual")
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


def identity_digest(identity: dict) -> str:
    """SHA-256 of a grid cell's ``identity`` (everything that determines its row), as its journal key."""
    return hashlib.sha256(json.dumps(identity, sort_keys=True, default=repr).encode()).hexdigest()
