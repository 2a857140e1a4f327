"""The one policy registry: names -> policies, for the analytic baselines and the learned agents alike.

Learned policies are registered by an entry-point string (``"module:function"``, as Gymnasium registers
envs) and imported only when made, so this package imports nothing above it and no torch.
"""

from __future__ import annotations

import importlib
from typing import Any

from baselines.policies import POLICIES, PolicyConfig
from baselines.protocol import Policy, env_robot_and_strategy, require_si_actions
from slip_common.config import ConfigError

#: Learned policies by name -> loader ``"module:function"``, called as ``loader(model_path, env=, gains=)``.
LEARNED_POLICIES: dict[str, str] = {
    "ppo-residual": "agents.residual_policy:load_residual_policy",
    "ppo-scratch": "agents.scratch:load_scratch_policy",
    "sac-residual": "agents.residual_policy:load_sac_residual_policy",
    "ppo-generalist": "agents.residual_policy:load_generalist_policy",
}


def known_policies() -> tuple[str, ...]:
    """Every policy name :func:`make_policy` accepts: the analytic ones, then the learned ones."""
    return (*POLICIES, *LEARNED_POLICIES)


def make_policy(
    name: str, env: Any = None, *, gains: PolicyConfig | None = None, model_path: str | None = None
) -> Policy:
    """Build the policy called ``name`` (one of :func:`known_policies`).

    Args:
        name: a registry name.
        env: the env the policy will drive; the robot and strategy come from it, so the policy plans
            for the body it drives. Its action space must be SI (``normalize_actions=False``).
        gains: the analytic gains (default: :class:`PolicyConfig`'s defaults).
        model_path: for a learned policy, the model zip (default: the shipped model).

    Raises:
        ConfigError: ``name`` is not registered.
        ValueError: ``env`` does not take SI actions (:func:`require_si_actions`).
    """
    if name in POLICIES:
        if env is not None:
            require_si_actions(env, f"the analytic policy {name!r}")
        robot, strategy = env_robot_and_strategy(env)
        return POLICIES[name](robot=robot, strategy=strategy, gains=gains)
    if name in LEARNED_POLICIES:
        module_name, function_name = LEARNED_POLICIES[name].split(":")
        loader = getattr(importlib.import_module(module_name), function_name)  # torch only when asked for
        return loader(model_path, env=env, gains=gains)
    raise ConfigError(f"unknown policy {name!r}; known policies: {', '.join(known_policies())}")
