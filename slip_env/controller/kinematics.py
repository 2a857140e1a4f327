"""The hopper as the laws read it: the leg's angle and rate, the foot's height, the leg's force and inertia,
and the energies (:data:`~slip_env.controller.records.CONTROLLER_PARAMS` ``p``, state ``c``, views ``v``)."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from slip_env.controller.numerics import drop_stale_law_cache
from slip_env.mujoco_native import MujocoViews, mj_energy_pos, mj_energy_vel, mj_subtree_vel

#: A stance counts as loaded past this leg compression (m): its contact losses are then liftoffs, not the
#: chatter of the impact, and its maximum compression is at least this (the rebound's loss is shared by it).
LOADED_COMPRESSION_M = 1e-3


@njit(cache=True)
def leg_angle_rad(p, qpos: np.ndarray) -> float:
    """The leg's absolute angle (rad, + = foot behind the hip): body pitch + hip angle, of ``qpos``."""
    return qpos[p.qpos_pitch] + qpos[p.qpos_hip]


@njit(cache=True)
def leg_rate_rad_per_s(p, qvel: np.ndarray) -> float:
    """The rate of :func:`leg_angle_rad` (rad/s), of ``qvel``."""
    return qvel[p.dof_pitch] + qvel[p.dof_hip]


@njit(cache=True)
def foot_height_m(p, v: MujocoViews) -> float:
    """Height (m) of the foot's lowest point, from the leg's kinematics: hip height, leg angle, compression."""
    qpos = v.qpos
    centre_distance = p.pivot_length_m - qpos[p.qpos_leg]
    return qpos[p.qpos_z] - centre_distance * math.cos(leg_angle_rad(p, qpos)) - p.foot_radius_m


@njit(cache=True)
def hip_extension_rate(p, v: MujocoViews) -> float:
    """Rate (m/s) at which the hip moves away from a planted foot along the leg axis.

    ``vx sin(phi) + vz cos(phi)`` with ``phi`` the absolute leg angle. Maximum compression is where
    this turns positive: unlike the prismatic joint's own rate, it follows the 30 kg body, not the
    light shank that rattles on the ground for a few milliseconds after impact.
    """
    phi = leg_angle_rad(p, v.qpos)
    return v.qvel[p.dof_x] * math.sin(phi) + v.qvel[p.dof_z] * math.cos(phi)


@njit(cache=True)
def leg_force_n(p, c, v: MujocoViews) -> float:
    """Spring plus thrust force along the leg now, N (positive = pushing the foot down)."""
    spring = c.stiffness_n_per_m * v.qpos[p.qpos_leg]
    return spring + (c.thrust_force_n if c.thrust_on else 0.0)


@njit(cache=True)
def leg_inertia_kg_m2(p, compression_m: float) -> float:
    """Pitch inertia of thigh + shank about the hip at this compression, kg m^2."""
    shank_com = p.shank_com_m - compression_m
    return p.leg_inertia_fixed_kg_m2 + p.segment_mass_kg * shank_com * shank_com


@njit(cache=True)
def mechanical_energy(v: MujocoViews) -> float:
    """Total mechanical energy of the model, J: gravity + joint springs + kinetic."""
    mj_energy_pos(v.model_address, v.data_address)
    mj_energy_vel(v.model_address, v.data_address)
    return v.energy[0] + v.energy[1]


@njit(cache=True)
def ballistic_energy_j(p, v: MujocoViews) -> float:
    """The energy (J) that can raise the centre of mass: gravity + joint springs + ``1/2 M |v_com|^2``; it leaves
    the centre of mass's velocity in ``v.subtree_linvel[0]`` for the laws that read it next.

    Why not the whole kinetic energy: in stance the leg rotates back at ``u cos(theta) / l`` and the torso
    moves faster than the centre of mass; the motion of the parts about the centre of mass (tens of J at
    10-15 m/s) carries no height (docs/design.md, "The apex").
    """
    mj_energy_pos(v.model_address, v.data_address)
    mj_subtree_vel(v.model_address, v.data_address)
    vx, vz = v.subtree_linvel[0, 0], v.subtree_linvel[0, 2]
    return v.energy[0] + 0.5 * p.total_mass_kg * (vx * vx + vz * vz)


@njit(cache=True)
def leg_spring_energy_j(p, c, v: MujocoViews) -> float:
    """Energy (J) in the leg's joint spring now: 1/2 k (q - q_spring)^2."""
    q = v.qpos[p.qpos_leg] - v.qpos_spring[p.qpos_leg]
    return 0.5 * c.stiffness_n_per_m * q * q


drop_stale_law_cache(globals())
