"""The apex laws: the rebound's push that gives the next apex its height, as ``apex_law`` selects it.

``"energy"`` balances the whole robot's mechanical energy (:func:`thrust_for_now`); ``"predicted"`` solves for
the push, or hold-back, whose predicted liftoff reaches the target apex (:func:`predicted_push_n`), booked in
the centre of mass's energy, with an integral on the liftoff's miss (:func:`book_liftoff_miss`). Why each has
its form: docs/design.md, "The apex".
"""

from __future__ import annotations

import math

from numba import njit

from slip_env.controller.kinematics import (
    ballistic_energy_j,
    leg_angle_rad,
    leg_spring_energy_j,
    mechanical_energy,
)
from slip_env.controller.numerics import drop_stale_law_cache, py_max, py_min, squared
from slip_env.mujoco_native import MujocoViews

#: ``apex_law: predicted``: the fraction of the energy the push missed at a liftoff that the next stances
#: add to their target (an integral on the miss: it takes the steady error out of the apex height).
LIFTOFF_SHORTFALL_GAIN = 0.5
#: ... and the bound of that sum and of the misses it takes in, in the robot's weight x leg length (46 J for
#: the 31.5 kg robot on a 0.6 m leg): a stance that could not reach its target says nothing of the bias.
LIFTOFF_SHORTFALL_MAX_WEIGHT_LEGS = 0.25
#: Step (s) of the stance prediction (:func:`predicted_vertical_energy_j`) ...
PREDICTION_STEP_S = 2.5e-4
#: ... and its largest number of steps (0.1 s, past the longest stance left).
PREDICTION_STEPS_MAX = 400
#: The push is solved to this energy (J) ...
PUSH_SOLVER_TOLERANCE_J = 0.1
#: ... in at most this many predictions beyond the two bounds.
PUSH_SOLVER_STEPS_MAX = 8
#: ``apex_law: energy``: the push's work still to do is spread over at least this much compression (m), so
#: the push stays finite as the leg nears rest length.
THRUST_LEVER_MIN_M = 0.01


@njit(cache=True)
def apex_law_energy_j(p, v: MujocoViews) -> float:
    """The energy (J) the apex law books: :func:`~slip_env.controller.kinematics.ballistic_energy_j`
    (``apex_law: predicted``) or :func:`~slip_env.controller.kinematics.mechanical_energy` (``energy``)."""
    return ballistic_energy_j(p, v) if p.apex_law_predicted else mechanical_energy(v)


@njit(cache=True)
def liftoff_energy_j(p, c, v: MujocoViews) -> float:
    """The energy (J) of the liftoff the apex law books: the spring's energy left in the leg goes into the
    shank, not the centre of mass, so the predicted law counts it as a loss."""
    if p.apex_law_predicted:
        return ballistic_energy_j(p, v) - leg_spring_energy_j(p, c, v)
    return mechanical_energy(v)


@njit(cache=True)
def target_apex_energy_j(p, c, forward_speed_m_per_s: float) -> float:
    """The energy (J) the stance should end with at this forward speed: the target apex's vertical energy
    (``c.energy_target_base_j``, set at maximum compression) plus ``1/2 M vx^2``, the forward part following the
    speed the push has."""
    return c.energy_target_base_j + 0.5 * p.total_mass_kg * squared(p, forward_speed_m_per_s)


@njit(cache=True)
def thrust_for_now(p, c, v: MujocoViews, energy_now_j: float) -> float:
    """``apex_law: energy``: the constant push (N) that would finish the stance with the target apex energy
    (docs/design.md)."""
    compression = v.qpos[p.qpos_leg]
    target_j = target_apex_energy_j(p, c, v.qvel[p.dof_x])
    remaining_loss_j = c.rebound_loss_j * py_max(compression, 0.0) / c.compression_at_max_m
    work_j = target_j - energy_now_j + remaining_loss_j
    # The actuator pushes, never pulls: a pull would lift the foot and unload the stance leg.
    return py_min(py_max(work_j / py_max(compression, THRUST_LEVER_MIN_M), 0.0), p.thrust_max_n)


@njit(cache=True)
def _slip_acceleration(p, stiffness_n_per_m: float, push_n: float, x_m: float, z_m: float) -> tuple[float, float]:
    """Acceleration (m/s^2) of the point mass ``M`` at ``(x, z)`` from the foot, on a massless spring leg."""
    r = math.sqrt(x_m * x_m + z_m * z_m)
    force = py_max(stiffness_n_per_m * (p.pivot_length_m - r) + push_n, 0.0)
    scale = force / (p.total_mass_kg * r)
    return scale * x_m, scale * z_m - p.gravity_m_per_s2


@njit(cache=True)
def predicted_vertical_energy_j(p, c, v: MujocoViews, push_n: float) -> float:
    """The vertical energy ``M g z + 1/2 M vz^2`` (J) of the centre of mass at the coming liftoff, if the leg
    added ``push_n`` along itself from now on (valid after
    :func:`~slip_env.controller.kinematics.ballistic_energy_j`).

    The rest of the stance as a spring-mass runner: RK4 from the hip's place over the foot with the centre
    of mass's velocity, until the leg is back at rest length and lengthening. Why predicted, not balanced:
    the spring's energy returns partly as forward speed, partly as height, in a split the leg angles still to
    come set; after a steep landing the last centimetres speed the runner up and take it from the height.
    """
    qpos = v.qpos
    angle = leg_angle_rad(p, qpos)
    distance = p.pivot_length_m - qpos[p.qpos_leg]
    x, z = distance * math.sin(angle), distance * math.cos(angle)
    vx, vz = v.subtree_linvel[0, 0], v.subtree_linvel[0, 2]
    z_start = z
    k, h = c.stiffness_n_per_m, PREDICTION_STEP_S
    rest = p.pivot_length_m
    previous_r, previous_z, previous_vz = math.sqrt(x * x + z * z), z, vz
    for _ in range(PREDICTION_STEPS_MAX):
        r = math.sqrt(x * x + z * z)
        if r >= rest and vx * x + vz * z > 0.0:
            # Back to the rest-length crossing within the last step (linear): the liftoff of the model.
            if r > previous_r:
                fraction = (rest - previous_r) / (r - previous_r)
                z = previous_z + fraction * (z - previous_z)
                vz = previous_vz + fraction * (vz - previous_vz)
            break
        previous_r, previous_z, previous_vz = r, z, vz
        ax1, az1 = _slip_acceleration(p, k, push_n, x, z)
        ax2, az2 = _slip_acceleration(p, k, push_n, x + 0.5 * h * vx, z + 0.5 * h * vz)
        ax3, az3 = _slip_acceleration(
            p, k, push_n, x + 0.5 * h * (vx + 0.5 * h * ax1), z + 0.5 * h * (vz + 0.5 * h * az1)
        )
        ax4, az4 = _slip_acceleration(p, k, push_n, x + h * (vx + 0.5 * h * ax2), z + h * (vz + 0.5 * h * az2))
        x += h * (vx + h * (ax1 + ax2 + ax3) / 6.0)
        z += h * (vz + h * (az1 + az2 + az3) / 6.0)
        vx += h * (ax1 + 2.0 * ax2 + 2.0 * ax3 + ax4) / 6.0
        vz += h * (az1 + 2.0 * az2 + 2.0 * az3 + az4) / 6.0
    com_z = v.subtree_com[0, 2] + (z - z_start)
    return p.total_weight_n * com_z + 0.5 * p.total_mass_kg * vz * vz


@njit(cache=True)
def predicted_push_n(p, c, v: MujocoViews) -> float:
    """``apex_law: predicted``: the constant push (N, negative = holding the spring back) whose predicted
    liftoff (:func:`predicted_vertical_energy_j`) reaches the target apex, less the losses still to come.

    The hold-back takes an excess out too (a landing flatter than planned turns forward speed into height),
    at most ``thrust_pull_max_fraction`` of the spring, so the leg keeps pressing the foot on the floor.
    """
    compression = v.qpos[p.qpos_leg]
    remaining_loss_j = c.rebound_loss_j * py_max(compression, 0.0) / c.compression_at_max_m
    target_j = c.energy_target_base_j + remaining_loss_j + c.liftoff_shortfall_j
    low = -p.thrust_pull_max_fraction * c.stiffness_n_per_m * py_max(compression, 0.0)
    high = p.thrust_max_n
    energy_low = predicted_vertical_energy_j(p, c, v, low)
    if energy_low >= target_j:
        return low
    energy_high = predicted_vertical_energy_j(p, c, v, high)
    if energy_high <= target_j:
        return high
    # The liftoff energy grows with the push, nearly in proportion: bracketing secant steps (Illinois).
    push, side = low, 0
    for _ in range(PUSH_SOLVER_STEPS_MAX):
        push = low + (target_j - energy_low) * (high - low) / (energy_high - energy_low)
        miss_j = predicted_vertical_energy_j(p, c, v, push) - target_j
        if abs(miss_j) <= PUSH_SOLVER_TOLERANCE_J:
            break
        if miss_j < 0.0:
            low, energy_low = push, miss_j + target_j
            if side == -1:
                energy_high = target_j + 0.5 * (energy_high - target_j)
            side = -1
        else:
            high, energy_high = push, miss_j + target_j
            if side == 1:
                energy_low = target_j + 0.5 * (energy_low - target_j)
            side = 1
    return push


@njit(cache=True)
def push_for_now(p, c, v: MujocoViews, energy_now_j: float) -> float:
    """The rebound's push now (N): :func:`predicted_push_n` or :func:`thrust_for_now`, as ``apex_law`` says."""
    return predicted_push_n(p, c, v) if p.apex_law_predicted else thrust_for_now(p, c, v, energy_now_j)


@njit(cache=True)
def book_liftoff_miss(p, c, v: MujocoViews, liftoff_energy_j: float) -> None:
    """``apex_law: predicted``: add what the push still missed at this liftoff to the next stances' target
    (the loss it books comes late, where too little compression is left; valid after
    :func:`liftoff_energy_j`)."""
    target_j = target_apex_energy_j(p, c, v.subtree_linvel[0, 0])
    miss_j = target_j - liftoff_energy_j
    bound_j = LIFTOFF_SHORTFALL_MAX_WEIGHT_LEGS * p.total_weight_n * p.leg_rest_length_m
    if abs(miss_j) <= bound_j:
        shortfall_j = c.liftoff_shortfall_j + LIFTOFF_SHORTFALL_GAIN * miss_j
        c.liftoff_shortfall_j = py_min(py_max(shortfall_j, -bound_j), bound_j)


drop_stale_law_cache(globals())
