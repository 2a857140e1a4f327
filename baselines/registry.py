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
#: Oracle policies by name -> factory ``(env, robot=, strategy=, gains=, **options)``: they need the env
#: itself (they step candidates on it), so :func:`make_policy` requires one.
ORACLE_POLICIES: dict[str, str] = {
    "predictive-sampling": "baselines.predictive_sampling:PredictiveSamplingPolicy",
}

LEARNED_POLICIES: dict[str, str] = {
    "ppo-residual": "agents.residual_policy:load_residual_policy",
    "ppo-scratch": "agents.scratch:load_scratch_policy",
    "sac-residual": "agents.residual_policy:load_sac_residual_policy",
    "ppo-generalist": "agents.residual_policy:load_generalist_policy",
    "ppo-robust": "agents.residual_policy:load_robust_policy",
}


def known_policies() -> tuple[str, ...]:
    """Every policy name :func:`make_policy` accepts: the analytic ones, the learned ones, then the oracles."""
    return (*POLICIES, *LEARNED_POLICIES, *ORACLE_POLICIES)


def make_policy(
    name: str,
    env: Any = None,
    *,
    gains: PolicyConfig | None = None,
    model_path: str | None = None,
    **options: Any,
) -> Policy:
    """Build the policy called ``name`` (one of :func:`known_policies`).

    Args:
        name: a registry name.
        env: the env the policy will drive; the robot and strategy come from it, so the policy plans
            for the body it drives. Its action space must be SI (``normalize_actions=False``).
        gains: the analytic gains (default: :class:`~baselines.policies.PolicyConfig`'s defaults).
        model_path: for a learned policy, the model zip (default: the shipped model).
        options: an oracle's own keywords (``predictive-sampling``: ``action_set``, ``horizon_hops``,
            ``grid_points``; :class:`baselines.predictive_sampling.PredictiveSamplingPolicy`). Why only
            there: the other policies take no options, and an ignored keyword would go unnoticed.

    Raises:
        ConfigError: ``name`` is not registered.
        ValueError: ``env`` does not take SI actions (:func:`~baselines.protocol.require_si_actions`);
            ``options`` given to a policy that takes none, or not the oracle's; an oracle without an env.
    """
    if name in ORACLE_POLICIES:
        module_name, class_name = ORACLE_POLICIES[name].split(":")
        factory = getattr(importlib.import_module(module_name), class_name)
        known = ("action_set", "horizon_hops", "grid_points")
        unknown = sorted(set(options) - set(known))
        if unknown:
            raise ValueError(f"options {unknown} are not options of {name!r}; its options: {list(known)}")
        if env is None:
            raise ValueError(f"env is required for the oracle {name!r}: it steps its candidate actions on it")
        robot, strategy = env_robot_and_strategy(env)
        return factory(env, robot=robot, strategy=strategy, gains=gains, **options)
    if options:
        raise ValueError(f"options {sorted(options)} given to {name!r}, which takes none (only the oracles "
                         f"{list(ORACLE_POLICIES)} take options)")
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
