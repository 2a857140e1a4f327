"""``SlipHopper-v0``: the MuJoCo SLIP hopper Gymnasium environment (registered on import)."""

from gymnasium.envs.registration import register, registry

from slip_env.hopper import SlipHopperEnv
from slip_env.profiles import ConstantProfile, MultistepProfile, paper_multistep, ultra_multistep

ENV_ID = "SlipHopper-v0"

if ENV_ID not in registry:
    register(id=ENV_ID, entry_point="slip_env.hopper:SlipHopperEnv", max_episode_steps=None)

__all__ = [
    "ENV_ID",
    "ConstantProfile",
    "MultistepProfile",
    "SlipHopperEnv",
    "paper_multistep",
    "ultra_multistep",
]
