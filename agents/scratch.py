"""The from-scratch learner's env and policy: ``SlipHopper-v0`` with ``normalize_actions=True``, no TMM.

Observation: the base observation (:mod:`slip_model.observation`, SI units) followed by the speed error
``target - forward speed`` (m/s), each divided by the residual learner's reference scale
(:data:`agents.residual.OBSERVATION_SCALES`). That is the residual learner's observation
(:data:`agents.residual.RESIDUAL_OBSERVATION_NAMES`) less TMM's action: TMM's action is the model-based
prior whose worth the comparison measures (a function of the base observation, so no information is
withheld), and the speed error is a quantity the learner could compute itself, given on its own scale
as the residual learner gets it. Action: the hopper's normalised ``[-1, 1]^2``
(:meth:`slip_env.hopper.SlipHopperEnv.action_to_si`).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from agents.hop_history import ObservationConfig
from agents.residual import OBSERVATION_SCALES
from agents.residual_policy import HopFeaturePolicy, hop_features, remember_hop
from baselines.protocol import require_si_actions
from slip_common.config import ConfigError
from slip_model.observation import FORWARD_SPEED, OBSERVATION_NAMES, TARGET_SPEED

#: The scratch observation's elements, in order.
SCRATCH_OBSERVATION_NAMES: tuple[str, ...] = (*OBSERVATION_NAMES, "speed_error")
_SCALES = np.array([OBSERVATION_SCALES[n] for n in SCRATCH_OBSERVATION_NAMES])


def scratch_observation(base_observation: np.ndarray) -> np.ndarray:
    """The scratch learner's observation (:data:`SCRATCH_OBSERVATION_NAMES`), scaled (float32)."""
    base = np.asarray(base_observation, dtype=np.float64).reshape(-1)
    full = np.concatenate([base, [base[TARGET_SPEED] - base[FORWARD_SPEED]]])
    return (full / _SCALES).astype(np.float32)


class ScratchObservation(gym.ObservationWrapper):
    """A normalised-action ``SlipHopper-v0`` seen through :func:`scratch_observation`."""

    def __init__(self, env: gym.Env) -> None:
        if not getattr(env.unwrapped, "normalize_actions", False):
            raise ValueError("ScratchObservation needs SlipHopper-v0 with normalize_actions=True")
        super().__init__(env)
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, shape=(len(SCRATCH_OBSERVATION_NAMES),),
                                                dtype=np.float32)

    def observation(self, observation: np.ndarray) -> np.ndarray:
        return scratch_observation(observation)


class ScratchPolicy(HopFeaturePolicy):
    """A from-scratch model as a policy of the SI env: base observation -> SI action.

    The model's normalised action maps to SI over the SI bounds of the env it drives (the training
    env's, for the same hopper config), as ``normalize_actions=True`` maps it. ``observation``: the model's
    recorded :class:`agents.hop_history.ObservationConfig`, built as for
    :class:`agents.residual_policy.ResidualPolicy` (their :class:`~agents.residual_policy.HopFeaturePolicy`,
    ``observe_hop`` included).
    """

    name = "ppo-scratch"

    def __init__(self, model: Any, si_low: np.ndarray, si_high: np.ndarray,
                 observation: ObservationConfig | None = None) -> None:
        self.model = model
        self.si_low = np.asarray(si_low, dtype=np.float64)
        self.si_high = np.asarray(si_high, dtype=np.float64)
        self._init_features(observation, len(SCRATCH_OBSERVATION_NAMES))

    def act(self, observation: np.ndarray, deterministic: bool = True) -> np.ndarray:
        inner = scratch_observation(observation)
        unit, _ = self.model.predict(hop_features(self, inner), deterministic=deterministic)
        unit = np.clip(np.asarray(unit, dtype=np.float64).reshape(2), -1.0, 1.0)
        remember_hop(self, inner, unit)
        return (self.si_low + (unit + 1.0) * 0.5 * (self.si_high - self.si_low)).astype(np.float32)


def _si_bounds(env: Any) -> tuple[np.ndarray, np.ndarray]:
    if env is not None and hasattr(env.unwrapped, "si_action_space"):
        space = env.unwrapped.si_action_space
    else:
        import slip_env  # noqa: F401

        probe = gym.make("SlipHopper-v0")
        space = probe.unwrapped.si_action_space
        probe.close()
    return space.low.astype(np.float64), space.high.astype(np.float64)


def load_scratch_policy(model_path: str | Path | None = None, env: Any = None, gains: Any = None) -> ScratchPolicy:
    """Load a from-scratch model zip the user named (there is no shipped one); ``gains`` is unused (no TMM).

    Why no default: an SB3 zip may carry pickled code, so only a file the caller names is loaded.
    """
    from agents.config import zip_config
    from agents.learners import algorithm_class

    if model_path is None:
        raise ConfigError("ppo-scratch has no shipped model: pass the model zip (--model)")
    path = Path(model_path)
    if not path.is_file():
        raise ConfigError(f"from-scratch model not found: {path}")
    if env is not None:
        require_si_actions(env, "the from-scratch policy")
    recorded = zip_config(path)
    algorithm = recorded.learner.algorithm if recorded is not None else "ppo"
    if recorded is not None and recorded.learner.action != "scratch":
        raise ValueError(f"{path} is a residual model (learner.action: {recorded.learner.action}): load it as "
                         "ppo-residual")
    model = algorithm_class(algorithm).load(path, device="cpu")
    low, high = _si_bounds(env)
    return ScratchPolicy(model, low, high, recorded.observation if recorded is not None else None)
