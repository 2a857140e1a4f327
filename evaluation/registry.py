"""Policy names -> policies, for the analytic baselines and the learned agents alike."""

from __future__ import annotations

from typing import Any

from baselines.config import ConfigError
from baselines.policies import POLICIES, PolicyConfig
from baselines.policies import make_policy as make_analytic_policy

LEARNED_POLICIES = ("ppo-residual",)


def known_policies() -> tuple[str, ...]:
    return (*POLICIES, *LEARNED_POLICIES)


def make_policy(name: str, env: Any = None, *, gains: PolicyConfig | None = None, model_path: str | None = None) -> Any:
    """A policy with SB3-style ``predict`` and a ``reset()`` for ``name`` (see :func:`known_policies`).

    ``ppo-residual`` loads the shipped model unless ``model_path`` names another zip file.
    """
    if name in POLICIES:
        return make_analytic_policy(name, env, gains=gains)
    if name == "ppo-residual":
        from agents.residual_policy import load_residual_policy  # torch is imported only when asked for

        return load_residual_policy(model_path, env=env, gains=gains)
    raise ConfigError(f"unknown policy {name!r}; known policies: {', '.join(known_policies())}")
