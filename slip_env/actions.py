"""The env's action: its space (SI, or normalised to [-1, 1]) and its map onto the SI action ``[stiffness N/m,
touchdown angle rad]`` the hop is run with.

A step's action is clipped once, to the action space (:meth:`ActionMap.clip`, whose flag is
``info["action_clipped"]``); the map of an action inside the space is affine and stays inside the SI bounds
(:meth:`ActionMap.to_si`).
"""

from __future__ import annotations

import numpy as np
from gymnasium import spaces

#: The action's elements, in order.
ACTION_NAMES = ("stiffness", "touchdown_angle")
#: The messages of the Gymnasium and SB3 env checkers that the SI action space earns (it is not normalised,
#: because N/m and rad are what the analytic policies command; ``normalize_actions=True`` earns neither).
SI_ACTION_CHECKER_WARNINGS = (
    "we recommend using a symmetric and normalized space",
    "We recommend you to use a symmetric and normalized Box action space",
)


class ActionMap:
    """The action space of an env built with ``normalize_actions`` and its map onto the SI bounds of ``config``
    (an :class:`~slip_env.config.EnvConfig`): the identity in the SI mode; with normalised actions ``-1`` -> the
    minimum and ``+1`` -> the maximum, as ``gymnasium.wrappers.RescaleAction`` maps them."""

    def __init__(self, config, normalize_actions: bool) -> None:
        self.normalize_actions = normalize_actions
        #: The SI action bounds [stiffness N/m, touchdown angle rad] (float32 values, as the SI space holds them).
        self.si_space = spaces.Box(
            low=np.array([config.stiffness_min_n_per_m, config.touchdown_angle_min_rad], dtype=np.float32),
            high=np.array([config.stiffness_max_n_per_m, config.touchdown_angle_max_rad], dtype=np.float32),
            dtype=np.float32,
        )
        if normalize_actions:
            self.space = spaces.Box(-1.0, 1.0, shape=(len(ACTION_NAMES),), dtype=np.float32)
        else:
            self.space = spaces.Box(self.si_space.low, self.si_space.high, dtype=np.float32)
        self._si_low = self.si_space.low.astype(np.float64)
        self._si_high = self.si_space.high.astype(np.float64)
        self._low = self.space.low.astype(np.float64)
        self._high = self.space.high.astype(np.float64)

    def clip(self, action: np.ndarray) -> tuple[np.ndarray, bool]:
        """``action`` (float64, of the action space's shape) clipped to the action space, and whether that
        changed it."""
        inside = np.clip(action, self._low, self._high)
        return inside, bool(np.any(inside != action))

    def to_si(self, inside: np.ndarray) -> tuple[float, float]:
        """An action inside the action space -> the SI ``(stiffness N/m, touchdown angle rad)``.

        The normalised map ``low + (a + 1) / 2 (high - low)`` cannot fall below ``low``; where ``high - low``
        is not exact in float64 its top may round one unit past ``high``, which is held at ``high``.
        """
        si = inside
        if self.normalize_actions:
            si = np.minimum(self._si_low + (inside + 1.0) * 0.5 * (self._si_high - self._si_low), self._si_high)
        return float(si[0]), float(si[1])

    def from_si(self, si_action: np.ndarray) -> np.ndarray:
        """An SI action, clipped to the SI bounds -> this env's action (float32). The normalised map of an
        action inside the bounds stays inside [-1, 1]: ``a - low <= high - low`` as rounded."""
        array = np.clip(np.asarray(si_action, dtype=np.float64).reshape(len(ACTION_NAMES)), self._si_low, self._si_high)
        if self.normalize_actions:
            array = 2.0 * (array - self._si_low) / (self._si_high - self._si_low) - 1.0
        return array.astype(np.float32)
