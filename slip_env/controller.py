"""The in-hop low-level controller: the paper's three-part controller, run inside one env step.

One env step is one hop, apex to apex; the policy sets the leg stiffness and the touchdown angle at
the apex and :class:`ThreePartController` does the rest, every ``control_period_s`` and at the hop's
events: the leg placement and soft landing in flight (speed), the hip torque that holds the body
level on average over the hop (attitude), and the thrust that gives the next apex its height. Why
each law has the form it has (the stance attitude law, the energy-based thrust, the landing servo)
is told in ``docs/design.md``, section "The in-hop controller: three parts".
"""

from __future__ import annotations

import enum
import math

import mujoco
import numpy as np

from slip_env.config import ControllerConfig, HopperConfig
from slip_env.model import HopperIndices

#: A stance counts as loaded (its contact losses are liftoffs, not impact chatter) past this compression, m.
LOADED_COMPRESSION_M = 1e-3
#: A liftoff needs the leg back within this fraction of its maximum compression (unloaded).
LIFTOFF_COMPRESSION_FRACTION = 0.25
#: The foot must stay off the floor this long for a contact loss to count as a liftoff, s.
LIFTOFF_DEBOUNCE_S = 5e-4


class Phase(enum.IntEnum):
    """Where the hopper is in a hop (the env's step starts and ends at the apex)."""

    DESCENT = 0
    COMPRESSION = 1
    REBOUND = 2
    ASCENT = 3


class LiftoffDetector:
    """Liftoff from MuJoCo's contacts: the first instant of a contact absence that lasts.

    A liftoff is a contact loss (i) after the leg has rebounded (compressed past
    :data:`LOADED_COMPRESSION_M` and the body moving away from the foot again, see
    :func:`hip_extension_rate`), (ii) with the leg back within :data:`LIFTOFF_COMPRESSION_FRACTION`
    of its maximum compression (a loaded leg cannot leave the ground, so a loss at maximum
    compression is never a liftoff), that (iii) lasts :data:`LIFTOFF_DEBOUNCE_S`; its time and
    state are those of the first step without contact.
    """

    def __init__(self, timestep_s: float) -> None:
        self.debounce_steps = max(1, round(LIFTOFF_DEBOUNCE_S / timestep_s))
        self.reset()

    def reset(self) -> None:
        self.rebounding = False
        self.steps_without_contact = 0
        self.liftoff_state: tuple[float, np.ndarray, np.ndarray] | None = None

    def update(
        self,
        in_contact: bool,
        max_compression_m: float,
        extension_rate_m_per_s: float,
        data: mujoco.MjData,
        compression_m: float = 0.0,
    ) -> bool:
        """Feed one physics step; True once the liftoff is confirmed (see :attr:`liftoff_state`)."""
        self.rebounding = self.rebounding or (max_compression_m > LOADED_COMPRESSION_M and extension_rate_m_per_s > 0)
        near_rest = compression_m <= LIFTOFF_COMPRESSION_FRACTION * max_compression_m
        if in_contact or not self.rebounding or not near_rest:
            self.steps_without_contact = 0
            return False
        if self.steps_without_contact == 0:
            self.liftoff_state = (float(data.time), data.qpos.copy(), data.qvel.copy())
        self.steps_without_contact += 1
        return self.steps_without_contact >= self.debounce_steps


def hip_extension_rate(data: mujoco.MjData, ids: HopperIndices) -> float:
    """Rate (m/s) at which the hip moves away from a planted foot along the leg axis.

    ``vx sin(phi) + vz cos(phi)`` with ``phi`` the absolute leg angle. Maximum compression is where
    this turns positive: unlike the prismatic joint's own rate, it follows the 30 kg body, not the
    light shank that rattles on the ground for a few milliseconds after impact.
    """
    phi = data.qpos[ids.qpos_pitch] + data.qpos[ids.qpos_hip]
    return float(data.qvel[ids.dof_x] * math.sin(phi) + data.qvel[ids.dof_z] * math.cos(phi))


def mechanical_energy(model: mujoco.MjModel, data: mujoco.MjData) -> float:
    """Total mechanical energy of the model, J: gravity + joint springs + kinetic."""
    mujoco.mj_energyPos(model, data)
    mujoco.mj_energyVel(model, data)
    return float(data.energy[0] + data.energy[1])


class ThreePartController:
    """Writes the hip torque and the leg actuator of one hopper (the laws: docs/design.md)."""

    def __init__(
        self,
        config: ControllerConfig,
        hopper: HopperConfig,
        model: mujoco.MjModel,
        data: mujoco.MjData,
        ids: HopperIndices,
    ) -> None:
        self.config = config
        self.model = model
        self.data = data
        self.ids = ids
        self.total_mass_kg = hopper.mass_kg + hopper.leg_mass_kg
        self.total_weight_n = self.total_mass_kg * hopper.gravity_m_per_s2
        self.gravity = hopper.gravity_m_per_s2
        self.friction_angle_rad = math.atan(hopper.friction_coefficient)
        self.leg_rest_length_m = hopper.leg_rest_length_m
        self.foot_radius_m = hopper.foot_radius_m
        self.pivot_length_m = hopper.leg_rest_length_m - hopper.foot_radius_m
        self.leg_extension_max_m = hopper.leg_extension_max_m
        self.body_pitch_inertia_kg_m2 = hopper.body_pitch_inertia_kg_m2
        self.segment_mass_kg = hopper.segment_mass_kg
        shank_length = hopper.leg_rest_length_m - hopper.thigh_length_m
        self.shank_com_m = hopper.thigh_length_m + 0.5 * shank_length
        self.thigh_com_m = 0.5 * hopper.thigh_length_m
        # thigh about the hip (a rod from the hip) + the shank about its own centre
        thigh_length = hopper.thigh_length_m
        self.leg_inertia_fixed_kg_m2 = hopper.segment_mass_kg * (thigh_length**2 / 3.0 + shank_length**2 / 12.0)
        self.inverse_body_inertia = 1.0 / hopper.body_pitch_inertia_kg_m2
        self.period_s = config.control_period_s
        self.leg_servo_kv = 2.0 * config.leg_servo_damping_ratio * math.sqrt(
            config.leg_servo_kp_n_per_m * hopper.segment_mass_kg
        )
        self.reset()

    def reset(self) -> None:
        """Forget the previous hops (the rebound-loss estimate) and set the flight servos."""
        self.stiffness_n_per_m = float(self.model.jnt_stiffness[self.ids.leg_joint])
        self.swing_target_rad = 0.0
        self.rebound_loss_j = 0.0
        self.thrust_force_n = 0.0
        self.thrust_on = False
        self.energy_touchdown_j = 0.0
        self.energy_max_compression_j = 0.0
        self.compression_at_max_m = 0.0
        self.energy_apex_j = 0.0
        self.apex_speed_m_per_s = 0.0
        self.energy_target_base_j = 0.0
        self.thrust_work_j = 0.0
        self.last_thrust_compression_m = 0.0
        self.brake_work_j = 0.0
        self.last_brake_compression_m = 0.0
        self.leg_retracted = False
        self.spring_slack = False
        self.landing_window_s: float | None = None
        self.set_leg_servo(0.0)
        self.data.ctrl[self.ids.hip_actuator] = 0.0

    # --- leg actuator modes -------------------------------------------------------------------
    def set_leg_servo(
        self, target_compression_m: float, target_rate_m_per_s: float = 0.0, feedforward_n: float = 0.0
    ) -> None:
        """Flight mode: servo on the compression and its rate, holding the spring (``+ k q``).

        ``F = Kp (q* - q) + Kv (q*' - q') + feedforward + k q``, positive = shortening the leg.
        """
        a = self.ids.leg_actuator
        kp = self.config.leg_servo_kp_n_per_m
        self.model.actuator_gainprm[a, 0] = 1.0
        self.model.actuator_biasprm[a, 0:3] = (0.0, -kp + self.stiffness_n_per_m, -self.leg_servo_kv)
        self.data.ctrl[a] = kp * target_compression_m + self.leg_servo_kv * target_rate_m_per_s + feedforward_n

    def update_landing(self, touchdown_leg_angle_rad: float, time_to_touchdown_s: float, leg_rate: float) -> None:
        """Flight before touchdown: the leg passes rest length at touchdown already shortening.

        A massless SLIP leg lands without impact; this leg's 0.75 kg shank, swung back to zero ground
        speed, would hit the floor at metres per second and bounce off it for milliseconds. The foot
        is at rest at touchdown when, besides the swing's retraction rate, the leg shortens at the
        speed ``c`` at which the hip closes on the landing point (:meth:`landing_rates`). So in the
        last ``tau0`` before the predicted touchdown the leg's extension over rest length follows
        ``c tau (tau0 - tau)^2 / tau0^2`` (``tau`` the time left): zero with zero rate at the window's
        start, zero with rate ``c`` at touchdown, at most ``4/27 c tau0``, which ``tau0`` keeps
        within 80 % of the joint's extension range. The feedforward holds the shank's acceleration
        and the centrifugal pull of the swinging leg (``m omega^2 r``).
        """
        centrifugal_n = self.segment_mass_kg * leg_rate * leg_rate * self.shank_com_m
        qpos = self.data.qpos
        leg_angle = float(qpos[self.ids.qpos_pitch] + qpos[self.ids.qpos_hip])
        centre_distance = self.pivot_length_m - float(qpos[self.ids.qpos_leg])
        foot_height = float(qpos[self.ids.qpos_z]) - centre_distance * math.cos(leg_angle) - self.foot_radius_m
        if self.landing_window_s is not None and foot_height < self.config.landing_release_height_m:
            # Let go just above the floor: a servo still pulling the shank up in the contact step
            # would throw the foot back off the floor.
            self.set_leg_force(0.0)
            return
        shortening = self.landing_rates(touchdown_leg_angle_rad, time_to_touchdown_s)[1]
        tau = time_to_touchdown_s
        if self.landing_window_s is None:
            if shortening <= 0.0:
                self.set_leg_servo(0.0, 0.0, centrifugal_n)
                return
            window = min(
                self.config.landing_window_s, 27.0 * 0.8 * self.leg_extension_max_m / (4.0 * shortening)
            )
            if tau > window:
                self.set_leg_servo(0.0, 0.0, centrifugal_n)
                return
            self.landing_window_s = window
        window = self.landing_window_s
        if tau <= 0.0:
            # Late (the foot is still above the floor at the predicted instant): keep shortening a
            # little slower than the hip closes in, so the foot comes down gently instead of hovering.
            compression = float(self.data.qpos[self.ids.qpos_leg])
            self.set_leg_servo(compression, self.config.landing_late_speed_ratio * shortening, centrifugal_n)
            return
        tau = min(tau, window)
        extension = shortening * tau * (window - tau) ** 2 / window**2
        extension_slope = shortening * (window**2 - 4.0 * tau * window + 3.0 * tau * tau) / window**2
        extension_curvature = shortening * (6.0 * tau - 4.0 * window) / window**2
        # compression q = -extension; d/dt = -d/dtau.
        self.set_leg_servo(
            -extension,
            extension_slope,
            -self.segment_mass_kg * extension_curvature + centrifugal_n,
        )

    def set_leg_force(self, extension_force_n: float) -> None:
        """Stance mode: a plain force along the leg, positive = extending (pushing the foot down).

        While :attr:`spring_slack` is set (a touchdown with the leg still beyond rest length) the
        actuator also cancels the spring (``+ k q``), which would otherwise pull the foot up.
        """
        a = self.ids.leg_actuator
        self.model.actuator_gainprm[a, 0] = 1.0
        self.model.actuator_biasprm[a, 0:3] = (0.0, self.stiffness_n_per_m if self.spring_slack else 0.0, 0.0)
        self.data.ctrl[a] = -extension_force_n

    def take_up_slack(self) -> None:
        """The leg has reached rest length in stance: from here on the spring acts in full."""
        self.spring_slack = False
        self.model.actuator_biasprm[self.ids.leg_actuator, 1] = 0.0

    # --- hip --------------------------------------------------------------------------------
    def update(self, phase: Phase) -> None:
        """Write the hip torque for ``phase`` and release the leg retraction when due (every period)."""
        cfg = self.config
        qpos, qvel, ids = self.data.qpos, self.data.qvel, self.ids
        pitch = qpos[ids.qpos_pitch]
        pitch_rate = qvel[ids.dof_pitch]
        if phase is Phase.REBOUND and self.thrust_on:
            self.update_thrust()
        elif phase is Phase.COMPRESSION and self.brake_work_j > 0.0:
            self.update_brake()
        if phase is Phase.COMPRESSION or phase is Phase.REBOUND:
            # Inlined (hot path) pitch - pitch_0 and H / I_body; see leg_inertia_kg_m2, angular_momentum_n_m_s.
            leg_angle = float(pitch + qpos[ids.qpos_hip])
            shank_com = self.shank_com_m - float(qpos[ids.qpos_leg])
            leg_inertia = self.leg_inertia_fixed_kg_m2 + self.segment_mass_kg * shank_com * shank_com
            mujoco.mj_subtreeVel(self.model, self.data)
            momentum = float(self.data.subtree_angmom[ids.torso_body, 1])
            torque = cfg.pitch_kp_n_m_per_rad * (float(pitch) + leg_inertia * self.inverse_body_inertia * leg_angle) + (
                cfg.pitch_kd_n_m_s_per_rad * self.inverse_body_inertia * momentum
            )
            limit = min(cfg.pitch_torque_max_n_m, self.friction_torque_limit_n_m(leg_angle))
        else:
            leg_angle = float(pitch + qpos[ids.qpos_hip])
            leg_rate = float(pitch_rate + qvel[ids.dof_hip])
            target = self.swing_target_rad
            if phase is Phase.DESCENT:
                time_to_touchdown = self.time_to_touchdown_s(target)
                if self.leg_retracted and time_to_touchdown < self.config.leg_extension_lead_s:
                    self.leg_retracted = False
                if not self.leg_retracted:
                    self.update_landing(target, time_to_touchdown, leg_rate)
            else:
                time_to_touchdown = math.inf
            torque = self.swing_torque_n_m(target, leg_angle, leg_rate, time_to_touchdown)
            limit = cfg.swing_torque_max_n_m
        self.data.ctrl[ids.hip_actuator] = min(max(torque, -limit), limit)

    def angular_momentum_n_m_s(self) -> float:
        """The whole hopper's angular momentum about its centre of mass (pitch axis), N m s."""
        mujoco.mj_subtreeVel(self.model, self.data)
        return float(self.data.subtree_angmom[self.ids.torso_body, 1])

    def leg_inertia_kg_m2(self, compression_m: float) -> float:
        """Pitch inertia of thigh + shank about the hip at this compression, kg m^2."""
        shank_com = self.shank_com_m - compression_m
        return self.leg_inertia_fixed_kg_m2 + self.segment_mass_kg * shank_com * shank_com

    def friction_torque_limit_n_m(self, leg_angle_rad: float) -> float:
        """Largest stance hip torque that keeps the ground force inside the friction cone, N m.

        A hip torque ``tau`` adds a force ``tau / l`` across the leg to the force ``F`` along it; the
        ground force then leans ``atan(tau / (F l))`` off the leg axis, which itself leans
        ``|theta|`` off the vertical. Keeping the sum under ``atan(mu)`` with a 20 % margin:
        ``tau <= 0.8 tan(atan(mu) - |theta|) F l``.
        """
        compression = float(self.data.qpos[self.ids.qpos_leg])
        leg_force = self.stiffness_n_per_m * compression + (self.thrust_force_n if self.thrust_on else 0.0)
        spare_angle = self.friction_angle_rad - abs(leg_angle_rad)
        if leg_force <= 0.0 or spare_angle <= 0.0:
            return 0.0
        return 0.8 * math.tan(spare_angle) * leg_force * (self.leg_rest_length_m - compression)

    def time_to_touchdown_s(self, touchdown_leg_angle_rad: float) -> float:
        """Ballistic time (s) until a rest-length leg at this angle reaches the floor.

        Predicted on the hopper's centre of mass, which internal forces (the swing, the landing
        servo pushing the body down as it pulls the shank up) cannot deflect, unlike the hip: the
        touchdown is when it falls to where it sits with the leg at rest length at this angle.
        """
        qpos, qvel, ids = self.data.qpos, self.data.qvel, self.ids
        angle = float(qpos[ids.qpos_pitch] + qpos[ids.qpos_hip])
        rate = float(qvel[ids.dof_pitch] + qvel[ids.dof_hip])
        compression, compression_rate = float(qpos[ids.qpos_leg]), float(qvel[ids.dof_leg])
        thigh_com, shank_com = self.thigh_com_m, self.shank_com_m - compression
        mass_ratio = self.segment_mass_kg / self.total_mass_kg
        cos_angle, sin_angle = math.cos(angle), math.sin(angle)
        com_z = float(qpos[ids.qpos_z]) - mass_ratio * (thigh_com + shank_com) * cos_angle
        com_vz = float(qvel[ids.dof_z]) + mass_ratio * (
            (thigh_com + shank_com) * sin_angle * rate + compression_rate * cos_angle
        )
        cos_touchdown = math.cos(touchdown_leg_angle_rad)
        hip_at_touchdown = self.pivot_length_m * cos_touchdown + self.foot_radius_m
        com_at_touchdown = hip_at_touchdown - mass_ratio * (thigh_com + self.shank_com_m) * cos_touchdown
        drop = com_z - com_at_touchdown
        g = self.gravity
        return max((com_vz + math.sqrt(max(com_vz * com_vz + 2.0 * g * drop, 0.0))) / g, 0.0)

    def touchdown_velocity_m_per_s(self, time_to_touchdown_s: float) -> tuple[float, float]:
        """The hip's ballistic velocity ``(vx, vz)`` at the predicted touchdown, m/s."""
        qvel = self.data.qvel
        return float(qvel[self.ids.dof_x]), float(qvel[self.ids.dof_z]) - self.gravity * time_to_touchdown_s

    def landing_rates(self, touchdown_leg_angle_rad: float, time_to_touchdown_s: float) -> tuple[float, float]:
        """Leg rotation rate (rad/s, + = backwards) and shortening rate (m/s) that land the foot at rest.

        With the hip moving at ``(vx, vz)`` and the leg at ``theta`` ahead of the vertical, the foot
        is still when the leg rotates back at ``(vx cos theta + vz sin theta) / l`` and shortens at
        ``vx sin theta - vz cos theta`` (the speed at which the hip closes on the landing point):
        a massless SLIP leg lands like that, and a 0.75 kg shank landing otherwise hits the floor at
        metres per second and bounces off it. Scaled by ``retraction_speed_ratio`` and
        ``landing_speed_ratio``; both >= 0.
        """
        vx, vz = self.touchdown_velocity_m_per_s(time_to_touchdown_s)
        theta = -touchdown_leg_angle_rad
        rotation = (vx * math.cos(theta) + vz * math.sin(theta)) / self.pivot_length_m
        shortening = vx * math.sin(theta) - vz * math.cos(theta)
        return (
            max(self.config.retraction_speed_ratio * rotation, 0.0),
            max(self.config.landing_speed_ratio * shortening, 0.0),
        )

    def retraction_offset_rad(self, retraction_rate_rad_per_s: float) -> float:
        """How far ahead of the touchdown angle the leg waits before it retracts, rad.

        Half the angle swept at the retraction rate in ``retraction_time_s`` (a constant-acceleration
        run-up from rest), capped at ``retraction_offset_max_rad``.
        """
        run_up_angle = 0.5 * retraction_rate_rad_per_s * self.config.retraction_time_s
        return min(run_up_angle, self.config.retraction_offset_max_rad)

    def swing_torque_n_m(
        self,
        touchdown_leg_angle_rad: float,
        leg_angle_rad: float,
        leg_rate_rad_per_s: float,
        time_to_touchdown_s: float,
    ) -> float:
        """Flight hip torque (N m) that lands the leg at ``touchdown_leg_angle_rad`` rotating back.

        The leg waits ahead of the touchdown angle by :meth:`retraction_offset_rad` (a PD hold);
        once the predicted time to touchdown is shorter than the run-up ``2 offset / rate`` it follows
        a cubic from its present angle and rate to the touchdown angle and the retraction rate at the
        predicted touchdown time, re-planned every control period (so the arrival is at the
        predicted touchdown whatever the servo lagged before), with the cubic's acceleration as a
        feedforward torque through the leg's inertia about the hip.
        """
        cfg = self.config
        rate = self.landing_rates(touchdown_leg_angle_rad, min(time_to_touchdown_s, 1.0))[0]
        offset = self.retraction_offset_rad(rate)
        run_up_s = 2.0 * offset / rate if rate > 0.0 else 0.0
        last_plan_s = 0.25 * self.period_s
        if time_to_touchdown_s > max(run_up_s, last_plan_s):
            hold = touchdown_leg_angle_rad - offset
            return cfg.swing_kp_n_m_per_rad * (hold - leg_angle_rad) - cfg.swing_kd_n_m_s_per_rad * leg_rate_rad_per_s
        horizon = max(time_to_touchdown_s, last_plan_s)
        gap = touchdown_leg_angle_rad - leg_angle_rad
        # Cubic Hermite from (angle, rate) now to (touchdown angle, retraction rate) after `horizon`.
        acceleration = 2.0 * (3.0 * gap - (2.0 * leg_rate_rad_per_s + rate) * horizon) / horizon**2
        inertia = self.leg_inertia_kg_m2(float(self.data.qpos[self.ids.qpos_leg]))
        return inertia * acceleration

    # --- events -------------------------------------------------------------------------------
    def on_apex(self, stiffness_n_per_m: float, touchdown_angle_rad: float) -> None:
        """Start a hop: set the spring, aim the leg at ``-touchdown_angle_rad``, extend it to rest."""
        self.stiffness_n_per_m = stiffness_n_per_m
        self.model.jnt_stiffness[self.ids.leg_joint] = stiffness_n_per_m
        self.swing_target_rad = -touchdown_angle_rad
        # The leg hangs retracted at the apex, its spring compressed by the servo that will let it
        # out again before touchdown: that spring energy is not the hop's to keep.
        self.energy_apex_j = mechanical_energy(self.model, self.data) - self.leg_spring_energy_j()
        self.apex_speed_m_per_s = float(self.data.qvel[self.ids.dof_x])
        # Stay retracted: the servo extends the leg leg_extension_lead_s before touchdown (see update).
        self.set_leg_servo(self.config.leg_retraction_m)
        self.leg_retracted = True
        self.landing_window_s = None

    def on_touchdown(self, apex_height_error_m: float) -> None:
        """Let the leg go: spring and damping only until maximum compression, plus the brake.

        ``apex_height_error_m`` = target - height of this hop's starting apex. A push can only add
        energy in the rebound, so an apex that came out too high (a braking stance turns forward
        energy into height) is corrected here: the same push, made while the leg compresses,
        removes ``thrust_height_gain * M g * excess`` (:meth:`update_brake`).
        """
        # A SLIP leg's spring only pushes: a foot that lands with the leg still a few mm beyond rest
        # length (the landing's timing error) would be pulled off the floor by k * extension, a few
        # hundred N at the stiffest legs, so the spring holds off until the leg is back at rest length.
        self.spring_slack = float(self.data.qpos[self.ids.qpos_leg]) < 0.0
        self.set_leg_force(0.0)
        self.thrust_force_n = 0.0
        self.thrust_on = False
        self.energy_touchdown_j = mechanical_energy(self.model, self.data)
        self.brake_work_j = max(-self.config.thrust_height_gain * self.total_weight_n * apex_height_error_m, 0.0)
        self.last_brake_compression_m = float(self.data.qpos[self.ids.qpos_leg])

    def update_brake(self) -> None:
        """Compression, every control period: push against the compression to take out ``brake_work_j``.

        The remaining work is spread over the compression still expected (that of the previous
        stance, at least 1 cm), so the push is done by maximum compression.
        """
        compression = float(self.data.qpos[self.ids.qpos_leg])
        self.brake_work_j -= self.thrust_force_n * max(compression - self.last_brake_compression_m, 0.0)
        self.last_brake_compression_m = compression
        expected = max(self.compression_at_max_m - compression, 0.01)
        self.thrust_force_n = min(max(self.brake_work_j, 0.0) / expected, self.config.thrust_max_n)
        self.set_leg_force(self.thrust_force_n)

    def on_max_compression(self, apex_height_error_m: float) -> None:
        """Start the thrust; ``apex_height_error_m`` = target - height of this hop's starting apex."""
        self.energy_max_compression_j = mechanical_energy(self.model, self.data)
        self.compression_at_max_m = max(float(self.data.qpos[self.ids.qpos_leg]), LOADED_COMPRESSION_M)
        # The target apex energy without its forward kinetic part, which follows vx during the push.
        self.energy_target_base_j = (
            self.energy_apex_j
            + self.config.thrust_height_gain * self.total_weight_n * apex_height_error_m
            - 0.5 * self.total_mass_kg * self.apex_speed_m_per_s**2
        )
        self.thrust_work_j = 0.0
        self.last_thrust_compression_m = self.compression_at_max_m
        self.thrust_force_n = self._thrust_for_now(self.energy_max_compression_j)
        self.set_thrust(True)

    def _thrust_for_now(self, energy_now_j: float) -> float:
        """The constant push (N) that would finish the stance with the target apex energy (module doc)."""
        compression = float(self.data.qpos[self.ids.qpos_leg])
        forward_speed = float(self.data.qvel[self.ids.dof_x])
        target_j = self.energy_target_base_j + 0.5 * self.total_mass_kg * forward_speed**2
        remaining_loss_j = self.rebound_loss_j * max(compression, 0.0) / self.compression_at_max_m
        work_j = target_j - energy_now_j + remaining_loss_j
        # The actuator pushes, never pulls: a pull would lift the foot and unload the stance leg.
        return min(max(work_j / max(compression, 0.01), 0.0), self.config.thrust_max_n)

    def update_thrust(self) -> None:
        """Rebound, every control period: book the work done so far and re-aim the push."""
        compression = float(self.data.qpos[self.ids.qpos_leg])
        self.thrust_work_j += self.thrust_force_n * (self.last_thrust_compression_m - compression)
        self.last_thrust_compression_m = compression
        self.thrust_force_n = self._thrust_for_now(mechanical_energy(self.model, self.data))
        self.set_leg_force(self.thrust_force_n)

    def set_thrust(self, on: bool) -> None:
        """Switch the rebound thrust on or off (off while the foot is in the air)."""
        self.thrust_on = on
        self.set_leg_force(self.thrust_force_n if on else 0.0)

    def on_liftoff(self, liftoff_compression_m: float, liftoff_energy_j: float) -> None:
        """Measure the rebound loss for the next hop, then retract the leg for the swing."""
        last_push_m = self.last_thrust_compression_m - liftoff_compression_m
        thrust_work_j = self.thrust_work_j + self.thrust_force_n * last_push_m
        self.rebound_loss_j = max(self.energy_max_compression_j + thrust_work_j - liftoff_energy_j, 0.0)
        self.thrust_on = False
        self.spring_slack = False
        self.set_leg_servo(self.config.leg_retraction_m)
        self.leg_retracted = True

    def leg_spring_energy_j(self) -> float:
        """Energy (J) in the leg's joint spring now: 1/2 k (q - q_spring)^2."""
        q = float(self.data.qpos[self.ids.qpos_leg]) - float(self.model.qpos_spring[self.ids.qpos_leg])
        return 0.5 * self.stiffness_n_per_m * q * q

    def leg_force_n(self) -> float:
        """Spring plus thrust force along the leg now, N (positive = pushing the foot down)."""
        spring = self.stiffness_n_per_m * float(self.data.qpos[self.ids.qpos_leg])
        return spring + (self.thrust_force_n if self.thrust_on else 0.0)
