"""``SlipHopper-v0``: the MuJoCo SLIP hopper Gymnasium environment (registered on import)."""

from gymnasium.envs.registration import register, registry

from slip_env.hopper import SlipHopperEnv
from slip_env.profiles import ConstantProfile, MultistepProfile, paper_multistep, ultra_multistep

ENV_ID = "SlipHopper-v0"

if ENV_ID not in registry:
    # Gymnasium's passive checker (a gym.make default) breaks every later step with a TypeError once the
    # first reset raised, e.g. on a bad option (Gymnasium 1.4); the test suite runs the full checker instead.
    register(id=ENV_ID, entry_point="slip_env.hopper:SlipHopperEnv", max_episode_steps=None, disable_env_checker=True)

__all__ = [
    "ENV_ID",
    "ConstantProfile",
    "MultistepProfile",
    "SlipHopperEnv",
    "paper_multistep",
    "ultra_multistep",
]
