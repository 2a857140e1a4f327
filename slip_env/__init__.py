"""``SlipHopper-v0``: the MuJoCo SLIP hopper Gymnasium environment, and ``SlipHopperResidual-v0``, the
same env with a residual action on top of TMM (both registered on import).

Both are registered by entry-point strings (``slip_env.hopper:SlipHopperEnv``,
``agents.residual:make_residual_env``), so importing this package imports neither mujoco nor
:mod:`agents`, torch or stable-baselines3; ``gym.make`` imports the entry point when the env is made.
``gym.make("slip_env:SlipHopperResidual-v0")`` imports this package first, for tools that take an env
id only (CleanRL's ``--env-id``). The names below are imported on first access.
"""

from __future__ import annotations

import importlib
from typing import Any

from gymnasium.envs.registration import register, registry

#: The env's id (``gym.make(ENV_ID)``) ...
ENV_ID = "SlipHopper-v0"
#: ... and the residual env's, TMM plus a residual action (:func:`agents.residual.make_residual_env`).
RESIDUAL_ENV_ID = "SlipHopperResidual-v0"

# Gymnasium's passive checker (a gym.make default) breaks every later step with a TypeError once the
# first reset raised, e.g. on a bad option (Gymnasium 1.4); the test suite runs the full checkers instead.
if ENV_ID not in registry:
    register(id=ENV_ID, entry_point="slip_env.hopper:SlipHopperEnv", max_episode_steps=None, disable_env_checker=True)
if RESIDUAL_ENV_ID not in registry:
    register(
        id=RESIDUAL_ENV_ID,
        entry_point="agents.residual:make_residual_env",
        max_episode_steps=None,
        disable_env_checker=True,
    )

#: Public name -> the module that defines it (imported lazily: the env class needs mujoco).
_LAZY = {
    "SlipHopperEnv": "slip_env.hopper",
    "ConstantProfile": "slip_env.profiles",
    "MultistepProfile": "slip_env.profiles",
    "paper_multistep": "slip_env.profiles",
    "ultra_multistep": "slip_env.profiles",
}


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'slip_env' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted([*globals(), *_LAZY])


__all__ = [
    "ENV_ID",
    "RESIDUAL_ENV_ID",
    "ConstantProfile",
    "MultistepProfile",
    "SlipHopperEnv",
    "paper_multistep",
    "ultra_multistep",
]
