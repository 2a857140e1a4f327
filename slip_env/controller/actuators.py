"""The leg actuator's two modes, a servo in flight and a force in stance, written into MuJoCo's actuator
parameters (``gainprm``, ``biasprm``, ``ctrl``); the hip motor takes its torque as ``ctrl`` directly."""

from __future__ import annotations

from numba import njit

from slip_env.controller.numerics import drop_stale_law_cache, py_max
from slip_env.mujoco_native import MujocoViews


@njit(cache=True)
def set_leg_servo(p, c, v: MujocoViews, target_compression_m: float, target_rate_m_per_s: float, feedforward_n: float):
    """Flight mode: servo on the compression and its rate, holding the spring (``+ k q``).

    ``F = Kp (q* - q) + Kv (q*' - q') + feedforward + k q``, positive = shortening the leg.
    """
    a = p.leg_actuator
    kp = p.leg_servo_kp_n_per_m
    v.actuator_gainprm[a, 0] = 1.0
    v.actuator_biasprm[a, 0] = 0.0
    v.actuator_biasprm[a, 1] = -kp + c.stiffness_n_per_m
    v.actuator_biasprm[a, 2] = -p.leg_servo_kv_n_s_per_m
    v.ctrl[a] = kp * target_compression_m + p.leg_servo_kv_n_s_per_m * target_rate_m_per_s + feedforward_n


@njit(cache=True)
def set_leg_force(p, c, v: MujocoViews, extension_force_n: float) -> None:
    """Stance mode: a plain force along the leg, positive = extending (pushing the foot down).

    While ``spring_slack`` is set (a touchdown with the leg still beyond rest length) the actuator
    also cancels the spring (``+ k q``), which would otherwise pull the foot up.
    """
    a = p.leg_actuator
    v.actuator_gainprm[a, 0] = 1.0
    v.actuator_biasprm[a, 0] = 0.0
    v.actuator_biasprm[a, 1] = c.stiffness_n_per_m if c.spring_slack else 0.0
    v.actuator_biasprm[a, 2] = 0.0
    v.ctrl[a] = -extension_force_n
    compression = v.qpos[p.qpos_leg]
    if extension_force_n < 0.0 and not c.spring_slack and compression > 0.0:
        # A hold-back is a fraction of the leg's passive force (spring and damping), step by step: as a force
        # held for a control period it outlasts that force's fall near liftoff and lifts the foot.
        fraction = -extension_force_n / (c.stiffness_n_per_m * compression)
        v.actuator_biasprm[a, 1] = fraction * c.stiffness_n_per_m
        v.actuator_biasprm[a, 2] = fraction * p.leg_damping_n_s_per_m
        v.ctrl[a] = 0.0


@njit(cache=True)
def push_work_j(push_n: float, from_m: float, to_m: float) -> float:
    """The work (J) of a push set to ``push_n`` at compression ``from_m`` as the leg extends to ``to_m``: a
    push is held constant, a hold-back (< 0) follows the spring (:func:`set_leg_force`), ``push / q0 * q``."""
    if push_n < 0.0 and from_m > 0.0:
        return push_n * (from_m * from_m - py_max(to_m, 0.0) ** 2) / (2.0 * from_m)
    return push_n * (from_m - to_m)


@njit(cache=True)
def take_up_slack(p, c, v: MujocoViews) -> None:
    """The leg has reached rest length in stance: from here on the spring acts in full."""
    c.spring_slack = False
    v.actuator_biasprm[p.leg_actuator, 1] = 0.0


@njit(cache=True)
def set_thrust(p, c, v: MujocoViews, on: bool) -> None:
    """Switch the rebound thrust on or off (off while the foot is in the air)."""
    c.thrust_on = on
    set_leg_force(p, c, v, c.thrust_force_n if on else 0.0)


drop_stale_law_cache(globals())
