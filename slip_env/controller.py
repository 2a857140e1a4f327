"""The in-hop low-level controller (placeholder; filled below)."""

from __future__ import annotations

import mujoco
import numpy as np

#: A stance counts as loaded (its contact losses are liftoffs, not impact chatter) past this compression, m.
LOADED_COMPRESSION_M = 1e-3
#: The foot must stay off the floor this long for a contact loss to count as a liftoff, s.
LIFTOFF_DEBOUNCE_S = 5e-4


class LiftoffDetector:
    """Liftoff from MuJoCo's contacts: the first instant of a contact absence that lasts.

    A soft contact under a light foot can drop out for a step or two while the leg is still loaded
    (the foot, shot down by the spring, is back at once): such chatter is part of the stance. A
    liftoff is a contact loss (i) after the leg has rebounded (compressed past
    :data:`LOADED_COMPRESSION_M` and extending again) that (ii) lasts :data:`LIFTOFF_DEBOUNCE_S`;
    its time and state are those of the first step without contact.
    """

    def __init__(self, timestep_s: float) -> None:
        self.debounce_steps = max(1, round(LIFTOFF_DEBOUNCE_S / timestep_s))
        self.reset()

    def reset(self) -> None:
        self.rebounding = False
        self.steps_without_contact = 0
        self.liftoff_state: tuple[float, np.ndarray, np.ndarray] | None = None

    def update(
        self, in_contact: bool, max_compression_m: float, compression_rate_m_per_s: float, data: mujoco.MjData
    ) -> bool:
        """Feed one physics step; True once the liftoff is confirmed (see :attr:`liftoff_state`)."""
        self.rebounding = self.rebounding or (max_compression_m > LOADED_COMPRESSION_M and compression_rate_m_per_s < 0)
        if in_contact or not self.rebounding:
            self.steps_without_contact = 0
            return False
        if self.steps_without_contact == 0:
            self.liftoff_state = (float(data.time), data.qpos.copy(), data.qvel.copy())
        self.steps_without_contact += 1
        return self.steps_without_contact >= self.debounce_steps
