"""When a stance is over: the liftoff rule, one physics step at a time, compiled for the hop loop
(:mod:`slip_env.hop_kernel`); the physics check runs the same rule from Python
(:class:`slip_env.physics_check.LiftoffDetector`)."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from slip_env import mujoco_native
from slip_env.controller.kinematics import LOADED_COMPRESSION_M
from slip_env.controller.numerics import SOURCES as LAW_SOURCES
from slip_model.numba_cache import drop_stale_cache

#: A liftoff needs the leg back within this fraction of its maximum compression (unloaded).
LIFTOFF_COMPRESSION_FRACTION = 0.25
#: The foot must stay off the floor this long for a contact loss to count as a liftoff, s.
LIFTOFF_DEBOUNCE_S = 5e-4

#: The liftoff detector's memory: whether the leg has rebounded, the run of steps without contact
#: and the time of its first step (NaN until a liftoff candidate); its state is kept beside it.
LIFTOFF_STATE = np.dtype(
    [
        ("debounce_steps", "i8"),
        ("rebounding", "?"),
        ("steps_without_contact", "i8"),
        ("liftoff_time_s", "f8"),
    ]
)


def liftoff_debounce_steps(timestep_s: float) -> int:
    """Physics steps a contact absence must last to count as a liftoff at this step size."""
    return max(1, round(LIFTOFF_DEBOUNCE_S / timestep_s))


@njit(cache=True)
def liftoff_reset(detector) -> None:
    """Forget the last stance (a new hop starts)."""
    detector.rebounding = False
    detector.steps_without_contact = 0
    detector.liftoff_time_s = math.nan


@njit(cache=True)
def liftoff_update(
    detector,
    in_contact: bool,
    max_compression_m: float,
    extension_rate_m_per_s: float,
    compression_m: float,
    time_s: float,
    qpos: np.ndarray,
    qvel: np.ndarray,
    liftoff_qpos: np.ndarray,
    liftoff_qvel: np.ndarray,
) -> bool:
    """Feed one physics step; True once the liftoff is confirmed.

    A liftoff is a contact loss (i) after the leg has rebounded (compressed past
    :data:`~slip_env.controller.kinematics.LOADED_COMPRESSION_M` and the body moving away from the foot again,
    see :func:`~slip_env.controller.kinematics.hip_extension_rate`), (ii) with the leg back within
    :data:`LIFTOFF_COMPRESSION_FRACTION` of its maximum compression (a loaded leg cannot leave the ground, so a
    loss at maximum compression is never a liftoff), that (iii) lasts :data:`LIFTOFF_DEBOUNCE_S`; its time
    (``liftoff_time_s``) and state (copied into ``liftoff_qpos``, ``liftoff_qvel``) are those of the
    first step without contact.
    """
    detector.rebounding = detector.rebounding or (
        max_compression_m > LOADED_COMPRESSION_M and extension_rate_m_per_s > 0
    )
    near_rest = compression_m <= LIFTOFF_COMPRESSION_FRACTION * max_compression_m
    if in_contact or not detector.rebounding or not near_rest:
        detector.steps_without_contact = 0
        return False
    if detector.steps_without_contact == 0:
        detector.liftoff_time_s = time_s
        liftoff_qpos[:] = qpos
        liftoff_qvel[:] = qvel
    detector.steps_without_contact += 1
    return detector.steps_without_contact >= detector.debounce_steps


# The rule reads the controller's loaded-compression threshold: its cache follows the controller's files.
drop_stale_cache(globals(), depends_on=LAW_SOURCES, key=mujoco_native.CACHE_KEY)
