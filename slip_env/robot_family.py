"""A family of robots around a nominal one: a leg rest length and a body mass, the other lengths scaled
with the leg, as ``SlipHopperEnv`` keyword overrides.

Why one home: the sweep maps such robots and the generalist residual trains on them; the two must
build the same robot for the same (leg, mass), or a training family would not be the swept one.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterable

from slip_env.config import SlipHopperConfig

#: The lengths a geometrically similar leg scales by default (a 0.45 m leg cannot keep a 0.3 m thigh
#: and 0.25 m of travel; the apex and fall heights scale with the hop).
SIMILAR_LEG_LENGTHS = ("thigh_length_m", "leg_compression_max_m", "apex_height_target_m", "fall_height_m")


def scalable_lengths() -> tuple[str, ...]:
    """The SlipHopperEnv options that are lengths (m) and may scale with the leg (not the leg itself).

    By the units convention of the config names: ``*_m`` is metres, ``*_per_m`` and ``*_n_m`` are not.
    """
    default = SlipHopperConfig()
    return tuple(
        f.name
        for section in (default.hopper, default.controller, default.env)
        for f in dataclasses.fields(section)
        if f.name.endswith("_m") and not f.name.endswith(("_per_m", "_n_m")) and f.name != "leg_rest_length_m"
    )


def similar_robot_overrides(
    nominal: SlipHopperConfig, leg_rest_length_m: float, mass_kg: float, scale_with_leg: Iterable[str]
) -> dict[str, float]:
    """The SlipHopperEnv keywords of the robot with this leg rest length (m) and body mass (kg).

    Every length named in ``scale_with_leg`` (each one of :func:`scalable_lengths`) is the nominal
    one times ``leg_rest_length_m / nominal leg``; everything else stays nominal.
    """
    overrides = {"leg_rest_length_m": float(leg_rest_length_m), "mass_kg": float(mass_kg)}
    for key in scale_with_leg:
        section = next(s for s in (nominal.hopper, nominal.controller, nominal.env) if hasattr(s, key))
        # length * leg / nominal, in this order: the sweep's shipped robots, to the last bit.
        overrides[key] = getattr(section, key) * leg_rest_length_m / nominal.hopper.leg_rest_length_m
    return overrides
