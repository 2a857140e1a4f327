"""The controller's two records: what is fixed for an env (:data:`CONTROLLER_PARAMS`) and what it remembers
(:data:`CONTROLLER_STATE`), each field declared once.

Every law is a compiled function of ``(p, c, v, ...)``: ``p`` a :data:`CONTROLLER_PARAMS` record, ``c`` a
:data:`CONTROLLER_STATE` record and ``v`` the ``MujocoViews`` (``slip_env.mujoco_native``) of the model and
data. Records are passed by reference: a law's writes to ``c`` are the caller's.

The params are made from their sources, field by field: every numeric field of
:class:`~slip_env.config.ControllerConfig` under its own name, the values derived from the configs
(:func:`derived_values`) and every index of ``slip_env.model.HopperIndices``. A key added to the
controller's config is therefore a field of ``p`` with nothing else to write. The state's fields are declared
with their initial values (:data:`STATE_FIELDS`); a reset copies :data:`INITIAL_STATE`.
"""

from __future__ import annotations

import dataclasses
import enum
import math

import numpy as np

from slip_env.config import ControllerConfig, HopperConfig
from slip_env.model import HopperIndices


class Phase(enum.IntEnum):
    """Where the hopper is in a hop (the env's step starts and ends at the apex)."""

    DESCENT = 0
    COMPRESSION = 1
    REBOUND = 2
    ASCENT = 3


# The phases as plain ints: what compiled code compares (an IntEnum member is a Python object).
DESCENT, COMPRESSION, REBOUND, ASCENT = (int(p) for p in Phase)

#: The record dtype of each kind of :class:`~slip_env.config.ControllerConfig` field; a text field (``apex_law``)
#: reaches the laws as the flag :func:`derived_values` makes of it.
CONFIG_FIELD_DTYPES: dict[str, str | None] = {"Real": "f8", "Integer": "i8", "Flag": "?", "Text": None}


def derived_values(config: ControllerConfig, hopper: HopperConfig) -> dict[str, float | bool]:
    """The params that follow from the configs, by field: the leg servo's damping gain, the apex law's flag
    and the robot's masses, lengths and inertias as the laws read them."""
    total_mass = hopper.mass_kg + hopper.leg_mass_kg
    shank_length = hopper.leg_rest_length_m - hopper.thigh_length_m
    thigh_length = hopper.thigh_length_m
    return {
        # critical damping at the shank's mass, times the damping ratio
        "leg_servo_kv_n_s_per_m": 2.0 * config.leg_servo_damping_ratio * math.sqrt(
            config.leg_servo_kp_n_per_m * hopper.segment_mass_kg
        ),
        "apex_law_predicted": config.apex_law == "predicted",
        "total_mass_kg": total_mass,
        "total_weight_n": total_mass * hopper.gravity_m_per_s2,
        "gravity_m_per_s2": hopper.gravity_m_per_s2,
        "friction_angle_rad": math.atan(hopper.friction_coefficient),
        "leg_rest_length_m": hopper.leg_rest_length_m,
        "foot_radius_m": hopper.foot_radius_m,
        # hip to the foot sphere's centre: the pivot of the stance leg
        "pivot_length_m": hopper.leg_rest_length_m - hopper.foot_radius_m,
        # the leg joint's damping: a hold-back follows the spring and this (actuators.set_leg_force)
        "leg_damping_n_s_per_m": hopper.leg_damping_n_s_per_m,
        "leg_extension_max_m": hopper.leg_extension_max_m,
        "segment_mass_kg": hopper.segment_mass_kg,
        "segment_mass_ratio": hopper.segment_mass_kg / total_mass,
        "shank_com_m": hopper.thigh_length_m + 0.5 * shank_length,
        "thigh_com_m": 0.5 * hopper.thigh_length_m,
        # thigh about the hip (a rod from the hip) + the shank about its own centre
        "leg_inertia_fixed_kg_m2": hopper.segment_mass_kg * (thigh_length**2 / 3.0 + shank_length**2 / 12.0),
        "inverse_body_inertia_per_kg_m2": 1.0 / hopper.body_pitch_inertia_kg_m2,
        # 2.0, read at run time: see slip_env.controller.numerics.squared
        "square_exponent": 2.0,
    }


def _config_fields() -> list[tuple[str, str]]:
    fields = []
    for f in dataclasses.fields(ControllerConfig):
        if f.type not in CONFIG_FIELD_DTYPES:
            raise TypeError(f"ControllerConfig.{f.name}: no record dtype for a {f.type} field")
        if CONFIG_FIELD_DTYPES[f.type] is not None:
            fields.append((f.name, CONFIG_FIELD_DTYPES[f.type]))
    return fields


def _dtype_of(value: float | bool) -> str:
    return "?" if isinstance(value, bool) else "f8"


#: Fixed per env: the controller's config, the values derived from it and the robot, and where the robot's
#: parts are in MuJoCo's arrays.
CONTROLLER_PARAMS = np.dtype(
    [
        *_config_fields(),
        *((name, _dtype_of(value)) for name, value in derived_values(ControllerConfig(), HopperConfig()).items()),
        *((f.name, "i8") for f in dataclasses.fields(HopperIndices)),
    ]
)

#: What the controller remembers within and across hops, each field with its value at the start of an episode.
STATE_FIELDS: tuple[tuple[str, str, float | bool], ...] = (
    ("stiffness_n_per_m", "f8", 0.0),  # the spring of this hop (at a reset: the model's)
    ("swing_target_rad", "f8", 0.0),  # the leg angle the swing lands at
    ("rebound_loss_j", "f8", 0.0),  # the energy the last rebound lost, measured at its liftoff
    ("thrust_force_n", "f8", 0.0),  # the push (or brake) along the leg now
    ("thrust_on", "?", False),  # the rebound's push acts (off while the foot is in the air)
    ("energy_max_compression_j", "f8", 0.0),  # the apex law's energy at maximum compression
    ("compression_at_max_m", "f8", 0.0),  # the compression there (at least LOADED_COMPRESSION_M)
    ("energy_apex_j", "f8", 0.0),  # the apex law's energy at this hop's apex, the leg's servo spring excluded
    ("apex_speed_m_per_s", "f8", 0.0),  # the forward speed there
    ("energy_target_base_j", "f8", 0.0),  # the target apex energy without its forward kinetic part
    ("thrust_work_j", "f8", 0.0),  # the push's work so far in this rebound
    ("last_thrust_compression_m", "f8", 0.0),  # the compression at the last push update
    ("brake_work_j", "f8", 0.0),  # the work the compression's brake has still to take out
    ("last_brake_compression_m", "f8", 0.0),  # the compression at the last brake update
    ("leg_retracted", "?", False),  # the flight servo holds the leg retracted (until leg_extension_lead_s)
    ("spring_slack", "?", False),  # landed with the leg beyond rest length: the spring is held off
    ("landing_window_s", "f8", math.nan),  # the soft landing's window; NaN = not started
    ("landing_released", "?", False),  # the landing servo has let the leg go (until touchdown)
    ("touchdown_ahead", "?", False),  # a touchdown has been predicted ahead in this descent
    ("late_since_s", "f8", math.nan),  # when the predicted touchdown passed in the air; NaN = not passed
    ("ground_estimate_m", "f8", 0.0),  # the floor it plans on: the episode starts over the nominal floor
    ("liftoff_shortfall_j", "f8", 0.0),  # apex_law predicted: the integral of the liftoff misses
    ("last_footfall_m", "f8", 0.0),  # the foot's height at the last touchdown
    ("landing_height_error_m", "f8", 0.0),  # the apex height error this landing's push corrects
)
#: The record of :data:`STATE_FIELDS`: what the controller remembers.
CONTROLLER_STATE = np.dtype([(name, dtype) for name, dtype, _ in STATE_FIELDS])
#: The state at the start of an episode (:data:`STATE_FIELDS`' values), one row.
INITIAL_STATE = np.array([tuple(initial for _, _, initial in STATE_FIELDS)], dtype=CONTROLLER_STATE)


def controller_params(config: ControllerConfig, hopper: HopperConfig, ids: HopperIndices) -> np.ndarray:
    """A one-row :data:`CONTROLLER_PARAMS` array for this controller config, robot and model."""
    values = {
        **{name: getattr(config, name) for name, _ in _config_fields()},
        **derived_values(config, hopper),
        **dataclasses.asdict(ids),
    }
    return np.array([tuple(values[name] for name in CONTROLLER_PARAMS.names)], dtype=CONTROLLER_PARAMS)


def new_controller_state() -> np.ndarray:
    """A one-row :data:`CONTROLLER_STATE` array at :data:`INITIAL_STATE`."""
    return INITIAL_STATE.copy()
