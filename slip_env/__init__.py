"""``SlipHopper-v0``: the MuJoCo SLIP hopper Gymnasium environment, and ``SlipHopperResidual-v0``, the
same env with a residual action on top of TMM (both registered on import).

``SlipHopperResidual-v0`` is registered by an entry-point string (``agents.residual:make_residual_env``),
so importing this package imports neither :mod:`agents` nor torch or stable-baselines3; ``gym.make``
imports the entry point when the env is made. ``gym.make("slip_env:SlipHopperResidual-v0")`` imports
this package first, for tools that take an env id only (CleanRL's ``--env-id``).
"""

from gymnasium.envs.registration import register, registry

from slip_env.hopper import SlipHopperEnv
from slip_env.profiles import ConstantProfile, MultistepProfile, paper_multistep, ultra_multistep

ENV_ID = "SlipHopper-v0"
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

__all__ = [
    "ENV_ID",
    "RESIDUAL_ENV_ID",
    "ConstantProfile",
    "MultistepProfile",
    "SlipHopperEnv",
    "paper_multistep",
    "ultra_multistep",
]
