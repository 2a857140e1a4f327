"""What a robot knows beyond its apex observation, opt-in: the last hops' observations and actions, the in-hop
controller's floor estimate and the last touchdown's timing error.

Section ``observation`` of a ``slip-bench train`` config (:class:`ObservationConfig`, every key off by
default, so the shipped models' observation is unchanged). :class:`HopFeatures` builds the learner's
observation from the learner's own observation at each apex (the residual's or the from-scratch one), and
:class:`HopHistoryObservation` is the Gymnasium wrapper that trains with it (a ``FrameStack`` over hops); the
loaded policies (:mod:`agents.residual_policy`, :mod:`agents.scratch`) build the same features with the same
class, so a model sees in evaluation what it saw in training.

Layout (every element float32), with ``o_t`` the learner's observation at this apex, ``a_t`` its action
(clipped to [-1, 1], as the env applied it) and ``K = history_hops``::

    o_t, o_{t-1}, a_{t-1}, o_{t-2}, a_{t-2}, ..., o_{t-K}, a_{t-K}, [ground estimate / 0.1 m], [timing error / 0.02 s]

Before ``K`` hops have passed the missing entries repeat the episode's first observation with a zero action
(Gymnasium's ``FrameStackObservation(padding_type="reset")`` pads alike). The two controller quantities
are the env's ``info`` of the hop just made, ``ground_estimate_m`` (the floor height the in-hop controller
plans the next landing on, learnt from its own footfalls) and ``touchdown_timing_error_s`` (the last
touchdown's time less the planned one, + = late): what a blind robot knows of the ground it met. Both are
0 at the episode's start and wherever the hop did not measure them (NaN). Divided by fixed reference scales
(:data:`GROUND_ESTIMATE_SCALE_M`, :data:`TIMING_ERROR_SCALE_S`) so the network sees values of order one.

A policy that uses them needs the ``info`` of every hop: :meth:`HopFeatures.observe_info`, which the
evaluation's episode loop calls through the policy's ``observe_hop(info)``
(``evaluation.shared.episode.run_episode``).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import gymnasium as gym
import numpy as np

from slip_common.config import require
from slip_model.params import Flag, Integer, parameters

#: The longest history a learner may see (hops).
MAX_HISTORY_HOPS = 8
#: Reference scale of the floor estimate (m): a few cm of floor are of order one.
GROUND_ESTIMATE_SCALE_M = 0.1
#: Reference scale of the touchdown timing error (s): a couple of hundredths of a second are of order one.
TIMING_ERROR_SCALE_S = 0.02
#: The ``info`` keys of the controller quantities (:mod:`slip_env.hop_record`).
GROUND_ESTIMATE_KEY = "ground_estimate_m"
TIMING_ERROR_KEY = "touchdown_timing_error_s"
#: The learner's action size (a residual or a normalised action: two elements).
ACTION_SIZE = 2


@parameters
class ObservationConfig:
    """Section ``observation``: what the learner sees beyond its apex observation (module docstring); all off.

    ``history_hops`` in [0, :data:`MAX_HISTORY_HOPS`]: the past hops' observations and actions;
    ``ground_estimate`` and ``touchdown_timing``: the controller's floor estimate and the last touchdown's
    timing error.
    """

    history_hops: Integer = 0
    ground_estimate: Flag = False
    touchdown_timing: Flag = False

    def __post_init__(self) -> None:
        require(0 <= self.history_hops <= MAX_HISTORY_HOPS,
                f"observation.history_hops must be in [0, {MAX_HISTORY_HOPS}], got {self.history_hops}")

    @property
    def enabled(self) -> bool:
        """Whether the observation differs from the learner's plain one."""
        return self.history_hops > 0 or self.ground_estimate or self.touchdown_timing

    @property
    def needs_info(self) -> bool:
        """Whether the features read each hop's ``info`` (the controller quantities)."""
        return self.ground_estimate or self.touchdown_timing


def _finite(value: Any) -> float:
    number = float(value)
    return number if math.isfinite(number) else 0.0


class HopFeatures:
    """The learner's observation with the history and controller quantities of ``config`` (module docstring).

    ``inner_size``: the length of the learner's own observation. Call :meth:`reset` at each episode's start,
    :meth:`features` at each apex, then :meth:`record` with that apex's observation and the action taken,
    and :meth:`observe_info` with the hop's ``info``.
    """

    def __init__(self, config: ObservationConfig, inner_size: int) -> None:
        self.config = config
        self.inner_size = int(inner_size)
        self.size = (self.inner_size * (1 + config.history_hops) + ACTION_SIZE * config.history_hops
                     + int(config.ground_estimate) + int(config.touchdown_timing))
        self.reset()

    def reset(self) -> None:
        """Forget the episode: no past hops, the controller quantities at 0."""
        self._past: list[tuple[np.ndarray, np.ndarray]] = []
        self.ground_estimate_m = 0.0
        self.timing_error_s = 0.0

    def features(self, inner: np.ndarray) -> np.ndarray:
        """The learner's observation at this apex, from its own observation ``inner`` (float32)."""
        inner = np.asarray(inner, dtype=np.float32).reshape(self.inner_size)
        parts = [inner]
        hops = self.config.history_hops
        if hops:
            first = self._past[-1][0] if self._past else inner  # the episode's first observation pads
            padding = (first, np.zeros(ACTION_SIZE, dtype=np.float32))
            past = self._past + [padding] * (hops - len(self._past))
            for observation, action in past:
                parts += [observation, action]
        if self.config.ground_estimate:
            parts.append(np.array([self.ground_estimate_m / GROUND_ESTIMATE_SCALE_M], dtype=np.float32))
        if self.config.touchdown_timing:
            parts.append(np.array([self.timing_error_s / TIMING_ERROR_SCALE_S], dtype=np.float32))
        return np.concatenate(parts).astype(np.float32)

    def record(self, inner: np.ndarray, action: np.ndarray) -> None:
        """Remember this apex's observation and the action taken (clipped to [-1, 1]), newest first."""
        if not self.config.history_hops:
            return
        observation = np.asarray(inner, dtype=np.float32).reshape(self.inner_size).copy()
        clipped = np.clip(np.asarray(action, dtype=np.float32).reshape(ACTION_SIZE), -1.0, 1.0)
        # Padding is needed only before K hops have passed, when nothing was dropped yet: the oldest entry
        # is then the episode's first observation.
        self._past = [(observation, clipped), *self._past][: self.config.history_hops]

    def observe_info(self, info: Mapping[str, Any]) -> None:
        """Take the controller quantities of the hop just made from its ``info`` (NaN -> 0).

        Raises KeyError naming the key if ``info`` lacks one that ``config`` asks for (an env of another version).
        """
        if self.config.ground_estimate:
            if GROUND_ESTIMATE_KEY not in info:
                raise KeyError(f"the env's info has no {GROUND_ESTIMATE_KEY!r} (observation.ground_estimate needs it)")
            self.ground_estimate_m = _finite(info[GROUND_ESTIMATE_KEY])
        if self.config.touchdown_timing:
            if TIMING_ERROR_KEY not in info:
                raise KeyError(f"the env's info has no {TIMING_ERROR_KEY!r} (observation.touchdown_timing needs it)")
            self.timing_error_s = _finite(info[TIMING_ERROR_KEY])


class HopHistoryObservation(gym.Wrapper):
    """A learner's env (its observation a flat ``Box``, its action in [-1, 1]^2) seen through :class:`HopFeatures`.

    Observation space: ``Box(-inf, inf, (HopFeatures.size,), float32)``; action, reward and ends unchanged.
    """

    def __init__(self, env: gym.Env, config: ObservationConfig) -> None:
        super().__init__(env)
        inner_size = int(np.prod(env.observation_space.shape))
        self.hop_features = HopFeatures(config, inner_size)
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, shape=(self.hop_features.size,), dtype=np.float32)
        self._inner = np.zeros(inner_size, dtype=np.float32)

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        inner, info = self.env.reset(seed=seed, options=options)
        self.hop_features.reset()
        self._inner = np.asarray(inner, dtype=np.float32)
        return self.hop_features.features(self._inner), info

    def step(self, action: np.ndarray):
        inner, reward, terminated, truncated, info = self.env.step(action)
        self.hop_features.record(self._inner, action)
        self.hop_features.observe_info(info)
        self._inner = np.asarray(inner, dtype=np.float32)
        return self.hop_features.features(self._inner), reward, terminated, truncated, info
