"""Loads and work of one hop, accumulated physics step by physics step inside the compiled hop loop.

After each ``mj_step`` MuJoCo's arrays hold the forces it applied during that step (computed in the
step's ``mj_forward``, at the state it started from) and the velocities it ended with. So:

- the ground reaction force is the ``foot_grf`` contact sensor (the floor's force on the foot, world
  frame, zero in flight), and ``force * dt`` is exactly the impulse the step applied;
- the work of a joint force over a step is ``force * (qvel_before + qvel_after) / 2 * dt``: a force held
  over the step changes the kinetic energy by exactly that (``actuator_velocity`` is the velocity the
  step started from). The displacement semi-implicit Euler makes, ``qvel_after * dt``, would count
  the stiff flight servo's steps (the leg's velocity changes by metres per second within one 0.5 ms
  step) as about 90 J of work a hop that changes the energy by 3 J;
- viscous damping is integrated implicitly, at the velocity the step ends with: ``-b qvel_after``.

The work terms then close a hop's energy balance against ``mj_energyPos`` + ``mj_energyVel`` to within
what the soft contact and the integrator dissipate (tests/test_env_loads.py; docs/design.md, "Loads and
energy", gives the figures).

Which measurement is read when (stance values at liftoff, work and cost of transport at the apex) and
what each means: :data:`slip_env.hop_record.MEASUREMENTS`. Why split the landing transient from the
rest of the stance: docs/design.md, "Loads and energy".
"""

from __future__ import annotations

import math

from numba import njit

from slip_env.mujoco_native import MujocoViews

#: The landing transient lasts this many contact time constants (``contact_timeconst_s``) from the
#: foot's first contact: the soft contact stops the unsprung shank and foot within about two.
IMPACT_WINDOW_TIMECONSTANTS = 10.0


@njit(cache=True)
def reset_loads(p, h, v: MujocoViews) -> None:
    """Zero the hop's running loads and work at its apex (the record's other fields:
    :func:`slip_env.hop_state.start_hop`)."""
    h.start_x_m = v.qpos[p.qpos_x]
    h.first_contact_time_s = math.inf
    h.running_peak_vertical_grf_n = 0.0
    h.running_peak_horizontal_grf_n = 0.0
    h.running_impact_n = 0.0
    h.running_vertical_impulse_n_s = 0.0
    h.running_horizontal_impulse_n_s = 0.0
    h.running_leg_positive_work_j = 0.0
    h.running_leg_negative_work_j = 0.0
    h.running_hip_positive_work_j = 0.0
    h.running_hip_negative_work_j = 0.0
    h.running_damping_work_j = 0.0


@njit(cache=True)
def accumulate_loads(p, lp, h, v: MujocoViews, dt: float, step_start_s: float) -> None:
    """Add the physics step that just ran (``dt`` s, started at ``step_start_s``) to the running values."""
    grf_x = v.sensordata[lp.grf_sensor]
    grf_z = v.sensordata[lp.grf_sensor + 2]
    if grf_z > 0.0:
        if h.first_contact_time_s == math.inf:
            h.first_contact_time_s = step_start_s
        if step_start_s - h.first_contact_time_s < lp.impact_window_s:
            if grf_z > h.running_impact_n:
                h.running_impact_n = grf_z
        else:
            if grf_z > h.running_peak_vertical_grf_n:
                h.running_peak_vertical_grf_n = grf_z
            if abs(grf_x) > h.running_peak_horizontal_grf_n:
                h.running_peak_horizontal_grf_n = abs(grf_x)
    h.running_vertical_impulse_n_s += grf_z * dt
    h.running_horizontal_impulse_n_s += grf_x * dt

    qvel = v.qvel
    leg_rate = 0.5 * (v.actuator_velocity[p.leg_actuator] + qvel[p.dof_leg])
    leg_work = (v.actuator_force[p.leg_actuator] + v.qfrc_spring[p.dof_leg]) * leg_rate * dt
    if leg_work > 0.0:
        h.running_leg_positive_work_j += leg_work
    else:
        h.running_leg_negative_work_j += leg_work
    hip_rate = 0.5 * (v.actuator_velocity[p.hip_actuator] + qvel[p.dof_hip])
    hip_work = v.actuator_force[p.hip_actuator] * hip_rate * dt
    if hip_work > 0.0:
        h.running_hip_positive_work_j += hip_work
    else:
        h.running_hip_negative_work_j += hip_work
    h.running_damping_work_j -= (v.dof_damping[p.dof_leg] * qvel[p.dof_leg] * leg_rate
                                 + v.dof_damping[p.dof_hip] * qvel[p.dof_hip] * hip_rate) * dt


@njit(cache=True)
def record_stance_loads(lp, h) -> None:
    """At liftoff: the stance's forces and impulses into the hop's measurements (``stance_time_s`` set)."""
    h.peak_vertical_grf_n = h.running_peak_vertical_grf_n
    h.peak_grf_body_weights = h.running_peak_vertical_grf_n / lp.weight_n
    h.touchdown_impact_n = h.running_impact_n
    h.peak_horizontal_grf_n = h.running_peak_horizontal_grf_n
    h.vertical_impulse_n_s = h.running_vertical_impulse_n_s
    h.horizontal_impulse_n_s = h.running_horizontal_impulse_n_s
    h.mean_vertical_grf_n = h.running_vertical_impulse_n_s / h.stance_time_s


@njit(cache=True)
def record_hop_work(p, lp, h, v: MujocoViews) -> None:
    """At the apex that ends the hop: its duration, travel, work terms and mechanical cost of transport."""
    h.hop_duration_s = h.time_s - h.start_time_s
    h.leg_positive_work_j = h.running_leg_positive_work_j
    h.leg_negative_work_j = h.running_leg_negative_work_j
    h.hip_positive_work_j = h.running_hip_positive_work_j
    h.hip_negative_work_j = h.running_hip_negative_work_j
    h.damping_work_j = h.running_damping_work_j
    h.hop_distance_m = v.qpos[p.qpos_x] - h.start_x_m
    if h.hop_distance_m > 0.0:
        positive_work = h.running_leg_positive_work_j + h.running_hip_positive_work_j
        h.cost_of_transport = positive_work / (lp.weight_n * h.hop_distance_m)
