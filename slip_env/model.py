"""Build the compiled MuJoCo model of the hopper from :class:`~slip_env.config.HopperConfig`.

The MJCF is the template ``assets/slip_hopper.xml``; this module fills it and looks up the indices
the controller and the env read every physics step, once, into :class:`HopperIndices`.
"""

from __future__ import annotations

import dataclasses
import string
from pathlib import Path

import mujoco

from slip_env import scenery
from slip_env.config import HopperConfig

#: The MJCF template of the hopper (``$name`` placeholders, filled by :func:`model_xml`).
ASSET_PATH = Path(__file__).resolve().parent / "assets" / "slip_hopper.xml"


def model_xml(config: HopperConfig, landing_marks: int = 0) -> str:
    """The MJCF text of the hopper described by ``config``; with ``landing_marks`` > 0 (a rendering env)
    also that many visual slabs of :mod:`slip_env.scenery`, and the physics floor in a group MuJoCo does not
    draw. The slabs never collide, so the physics is the same either way."""
    if landing_marks < 0:
        raise ValueError(f"landing_marks must be >= 0, got {landing_marks}")
    segment_mass = config.segment_mass_kg
    thigh_len = config.thigh_length_m
    shank_len = config.leg_rest_length_m - config.thigh_length_m
    foot_center = config.leg_rest_length_m - config.foot_radius_m
    values = {
        "timestep": repr(config.timestep_s),
        "integrator": config.integrator,
        "cone": config.friction_cone,
        "gravity": repr(config.gravity_m_per_s2),
        "friction": repr(config.friction_coefficient),
        "contact_timeconst": repr(config.contact_timeconst_s),
        "contact_dampratio": repr(config.contact_dampratio),
        "contact_impedance_min": repr(config.contact_impedance_min),
        "contact_impedance_width": repr(config.contact_impedance_width_m),
        "impratio": repr(config.friction_impratio),
        "body_mass": repr(config.mass_kg),
        "body_pitch_inertia": repr(config.body_pitch_inertia_kg_m2),
        # roll/yaw inertias are irrelevant in the plane; keep them of the same order for the compiler
        "body_inertia_side": repr(config.body_pitch_inertia_kg_m2),
        "hip_damping": repr(config.hip_damping_n_m_s_per_rad),
        "leg_damping": repr(config.leg_damping_n_s_per_m),
        "segment_mass": repr(segment_mass),
        "thigh_com": repr(0.5 * thigh_len),
        "thigh_length": repr(thigh_len),
        "thigh_inertia": repr(segment_mass * thigh_len**2 / 12.0),
        "shank_com": repr(thigh_len + 0.5 * shank_len),
        "shank_inertia": repr(segment_mass * shank_len**2 / 12.0),
        "rod_axial_inertia": repr(max(segment_mass * 1e-4, 1e-9)),
        "foot_center": repr(foot_center),
        "foot_radius": repr(config.foot_radius_m),
        "leg_compression_max": repr(config.leg_compression_max_m),
        "leg_extension_max": repr(config.leg_extension_max_m),
        "floor_group": str(scenery.HIDDEN_GROUP if landing_marks else 0),
        "scenery": scenery.scenery_xml(landing_marks) if landing_marks else "",
    }
    return string.Template(ASSET_PATH.read_text()).substitute(values)


def build_model(config: HopperConfig, landing_marks: int = 0) -> mujoco.MjModel:
    """Compile the hopper of ``config`` (``landing_marks``: see :func:`model_xml`)."""
    return mujoco.MjModel.from_xml_string(model_xml(config, landing_marks))


@dataclasses.dataclass(frozen=True)
class HopperIndices:
    """Addresses in ``qpos``/``qvel``/``ctrl``/``sensordata`` and ids of the hopper's named elements."""

    qpos_x: int
    qpos_z: int
    qpos_pitch: int
    qpos_hip: int
    qpos_leg: int
    dof_x: int
    dof_z: int
    dof_pitch: int
    dof_hip: int
    dof_leg: int
    leg_joint: int
    hip_actuator: int
    leg_actuator: int
    foot_geom: int
    floor_geom: int
    torso_body: int
    camera: int
    foot_contact_sensor: int
    foot_grf_sensor: int

    @classmethod
    def of(cls, model: mujoco.MjModel) -> HopperIndices:
        def joint(name: str) -> int:
            return mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, name)

        def named(kind: mujoco.mjtObj, name: str) -> int:
            index = mujoco.mj_name2id(model, kind, name)
            if index < 0:
                raise KeyError(f"the hopper model has no {kind.name} named {name!r}")
            return index

        ids = {name: named(mujoco.mjtObj.mjOBJ_JOINT, name) for name in ("rootx", "rootz", "rooty", "hip", "leg")}
        return cls(
            qpos_x=int(model.jnt_qposadr[ids["rootx"]]),
            qpos_z=int(model.jnt_qposadr[ids["rootz"]]),
            qpos_pitch=int(model.jnt_qposadr[ids["rooty"]]),
            qpos_hip=int(model.jnt_qposadr[ids["hip"]]),
            qpos_leg=int(model.jnt_qposadr[ids["leg"]]),
            dof_x=int(model.jnt_dofadr[ids["rootx"]]),
            dof_z=int(model.jnt_dofadr[ids["rootz"]]),
            dof_pitch=int(model.jnt_dofadr[ids["rooty"]]),
            dof_hip=int(model.jnt_dofadr[ids["hip"]]),
            dof_leg=int(model.jnt_dofadr[ids["leg"]]),
            leg_joint=joint("leg"),
            hip_actuator=named(mujoco.mjtObj.mjOBJ_ACTUATOR, "hip_motor"),
            leg_actuator=named(mujoco.mjtObj.mjOBJ_ACTUATOR, "leg_motor"),
            foot_geom=named(mujoco.mjtObj.mjOBJ_GEOM, "foot"),
            floor_geom=named(mujoco.mjtObj.mjOBJ_GEOM, "floor"),
            torso_body=named(mujoco.mjtObj.mjOBJ_BODY, "torso"),
            camera=named(mujoco.mjtObj.mjOBJ_CAMERA, "side_track"),
            foot_contact_sensor=int(model.sensor_adr[named(mujoco.mjtObj.mjOBJ_SENSOR, "foot_contact")]),
            foot_grf_sensor=int(model.sensor_adr[named(mujoco.mjtObj.mjOBJ_SENSOR, "foot_grf")]),
        )
