"""What one hop measures and how it can end, each declared once.

:data:`MEASUREMENTS` declares every hop measurement (its name in :class:`HopMeasurement` and in the env's
``info``, its field in the compiled loop's record, dtype, unit, value before it is measured, meaning) and
:data:`TERMINATIONS` every way a hop can end the episode (its name, its code in the record, meaning).
Everything else is made from them: the measurement fields of :data:`slip_env.hop_state.HOP_STATE` and
their initial values, :class:`HopMeasurement` and its reading of a finished record, the measurements in
the env's ``info`` and the Info and Termination lists of the env's docstring, so a measurement cannot be
left out of one of them (docs/design.md, "Adding a hop measurement").
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from typing import Any

import numpy as np


@dataclasses.dataclass(frozen=True)
class Termination:
    """One way a hop ends the episode: ``name`` (``info["termination"]``) and when it happens."""

    name: str
    doc: str


#: The terminations, in the order of their codes in the hop record (code 0 = none, then these from 1).
TERMINATIONS: tuple[Termination, ...] = (
    Termination("unstable", "non-finite state or a MuJoCo instability/overflow warning, seen within a control "
                "period (MuJoCo's automatic reset is disabled, so its rewound clock cannot stall the hop); the "
                "observation is then the last apex's and ``x_position`` and ``body_pitch`` in ``info`` are NaN"),
    Termination("fall_height", "the hip below ``fall_height_m``"),
    Termination("fall_pitch", "``|body pitch|`` above ``fall_pitch_rad``"),
    Termination("no_apex", "no apex within ``apex_time_cap_s`` of the last one"),
    Termination("foot_slip", "the foot slid more than ``foot_slip_max_m`` during the stance"),
)
#: The names by code: ``TERMINATION_NAMES[code]`` (None for code 0, no termination).
TERMINATION_NAMES: tuple[str | None, ...] = (None, *(t.name for t in TERMINATIONS))
#: The record's code of each termination name.
TERMINATION_CODES: dict[str, int] = {t.name: code for code, t in enumerate(TERMINATIONS, start=1)}


def termination_name(code: Any) -> str | None:
    """The name of a record's termination code (None = the hop did not end the episode)."""
    return TERMINATION_NAMES[int(code)]


@dataclasses.dataclass(frozen=True)
class Measurement:
    """One hop measurement: ``name`` in :class:`HopMeasurement` and ``info``, ``field`` in the hop record.

    ``initial`` is its value until the hop measures it (NaN = not reached); ``read`` turns the record's
    value into the Python value :class:`HopMeasurement` holds.
    """

    name: str
    field: str
    unit: str
    doc: str
    dtype: str = "f8"
    initial: float | int = math.nan
    read: Callable[[Any], Any] = float
    python_type: type | str = float


#: Every hop measurement, in the order of ``info``. The compiled loop writes each ``field``.
MEASUREMENTS: tuple[Measurement, ...] = (
    Measurement("stance_time", "stance_time_s", "s", "touchdown to liftoff"),
    Measurement("touchdown_angle", "touchdown_angle_measured_rad", "rad",
                "measured: the landed leg angle, magnitude behind the vertical"),
    Measurement("liftoff_angle", "liftoff_angle_rad", "rad", "the leg angle at liftoff, ahead of the vertical"),
    Measurement("apex_height", "apex_height_m", "m", "at the new apex, above the ground the hopper stands on"),
    Measurement("forward_speed", "forward_speed_m_per_s", "m/s", "at the new apex"),
    Measurement("touchdown_vertical_speed", "touchdown_vertical_speed_m_per_s", "m/s", "measured at touchdown"),
    Measurement("touchdown_timing_error_s", "touchdown_timing_error_s", "s",
                "the touchdown's time less the instant the in-hop controller planned it for, + = late"),
    Measurement("ground_estimate_m", "ground_estimate_m", "m",
                "the floor height the in-hop controller plans the next landing on, learnt from its own footfalls "
                "(the foot's height at touchdown, from its leg kinematics): it never reads the floor's position"),
    Measurement("max_compression", "max_compression_m", "m", "of the leg in the stance"),
    Measurement("peak_leg_force", "peak_leg_force_n", "N", "spring + thrust, largest in the stance"),
    Measurement("thrust_force", "thrust_force_n", "N", "the rebound's push along the leg, >= 0"),
    Measurement("foot_slip", "foot_slip_m", "m", "largest sliding at the contact in the stance, rolling excluded"),
    Measurement("contact_dropouts", "contact_dropouts", "steps", "stance physics steps without a foot-floor contact",
                dtype="i8", initial=0, read=int, python_type=int),
    Measurement("termination", "termination", "name", "the termination's name (Episode End), None if the hop did not "
                "end the episode", dtype="i8", initial=0, read=termination_name, python_type="str | None"),
    Measurement("peak_vertical_grf_n", "peak_vertical_grf_n", "N",
                "the floor's largest vertical force on the foot in the stance after the landing transient (the "
                "active peak, the spring's; the transient's own peak is ``touchdown_impact_n``)"),
    Measurement("peak_grf_body_weights", "peak_grf_body_weights", "BW",
                "``peak_vertical_grf_n`` in body weights (the whole robot's mass x g)"),
    Measurement("touchdown_impact_n", "touchdown_impact_n", "N",
                "the largest vertical force of the landing transient: the first 10 contact time constants after "
                "the foot meets the floor (1 ms by default), while the soft contact stops the unsprung shank and "
                "foot; its height scales with the contact's stiffness, its impulse is the foot's momentum"),
    Measurement("peak_horizontal_grf_n", "peak_horizontal_grf_n", "N",
                "the floor's largest horizontal force on the foot (magnitude) after the landing transient"),
    Measurement("mean_vertical_grf_n", "mean_vertical_grf_n", "N",
                "``vertical_impulse_n_s / stance_time``: the stance-averaged vertical force"),
    Measurement("vertical_impulse_n_s", "vertical_impulse_n_s", "N s",
                "the floor's vertical impulse on the foot over the stance (its landing transient included)"),
    Measurement("horizontal_impulse_n_s", "horizontal_impulse_n_s", "N s",
                "the floor's horizontal impulse on the foot over the stance, + = forward (propulsive)"),
    Measurement("hop_duration_s", "hop_duration_s", "s", "apex to apex"),
    Measurement("hop_distance_m", "hop_distance_m", "m", "the body's travel in x, apex to apex"),
    Measurement("leg_positive_work_j", "leg_positive_work_j", "J",
                "over the hop, the positive work of the leg's spring and actuator (flight servo, thrust) on the "
                "prismatic joint: the integral of max(force x velocity, 0)"),
    Measurement("leg_negative_work_j", "leg_negative_work_j", "J",
                "over the hop, their negative work (<= 0): the integral of min(force x velocity, 0)"),
    Measurement("hip_positive_work_j", "hip_positive_work_j", "J", "over the hop, the hip motor's positive work"),
    Measurement("hip_negative_work_j", "hip_negative_work_j", "J",
                "over the hop, the hip motor's negative work (<= 0)"),
    Measurement("damping_work_j", "damping_work_j", "J",
                "over the hop, the work of the joints' viscous damping (<= 0): energy the robot itself dissipates"),
    Measurement("cost_of_transport", "cost_of_transport", "1",
                "mechanical: ``(leg_positive_work_j + hip_positive_work_j) / (m g hop_distance_m)``, m the whole "
                "robot's mass; positive work because an actuator that emulates the spring pays for the work it "
                "does and gets nothing back for the work done on it (no regeneration); NaN if the hop did not "
                "travel forward"),
    Measurement("push_impulse_n_s", "push_applied_impulse_n_s", "N s",
                "the push this hop applied (slip_env.disturbances), signed along x, 0.0 = none", initial=0.0),
    Measurement("push_time_s", "push_applied_time_s", "s",
                "when it was applied, MuJoCo's clock; inf = none (a NaN would make two equal infos unequal)",
                initial=math.inf),
)

#: The measurements' names, in the order of ``info``.
MEASUREMENT_NAMES: tuple[str, ...] = tuple(m.name for m in MEASUREMENTS)
#: The measurement fields of the hop record, as ``numpy.dtype`` entries.
MEASUREMENT_FIELDS: list[tuple[str, str]] = [(m.field, m.dtype) for m in MEASUREMENTS]


def _check_declarations() -> None:
    """Raise ValueError on a name, field or termination declared twice."""
    for label, values in (("name", MEASUREMENT_NAMES), ("field", [m.field for m in MEASUREMENTS]),
                          ("termination", [t.name for t in TERMINATIONS])):
        repeated = sorted({v for v in values if list(values).count(v) > 1})
        if repeated:
            raise ValueError(f"slip_env.hop_record: {label}(s) declared twice: {repeated}")


_check_declarations()


def initial_values(dtype: np.dtype) -> np.void:
    """A record of ``dtype`` (a :data:`~slip_env.hop_state.HOP_STATE`) with every measurement at its
    ``initial`` value and every other field 0; raises ValueError if a measurement has no field there."""
    missing = [m.field for m in MEASUREMENTS if m.field not in dtype.names]
    if missing:
        raise ValueError(f"the hop record has no field for measurement(s) {missing}")
    record = np.zeros(1, dtype)[0]
    for m in MEASUREMENTS:
        record[m.field] = m.initial
    return record


def _measurement_doc() -> str:
    lines = [
        "What one hop measured (:data:`slip_env.hop_record.MEASUREMENTS`). SI units; angles from the",
        "vertical (rad, of the leg axis: body pitch + hip angle); NaN = not reached.",
        "",
    ]
    lines += [f"- ``{m.name}`` ({m.unit}): {m.doc}" for m in MEASUREMENTS]
    return "\n".join(lines)


def _of_hop(cls: type, hop: np.void) -> Any:
    """The measurements of a finished :data:`~slip_env.hop_state.HOP_STATE` record."""
    return cls(**{m.name: m.read(hop[m.field]) for m in MEASUREMENTS})


def _as_info(self: Any) -> dict[str, Any]:
    """The measurements by name, in :data:`MEASUREMENTS` order (the env's ``info`` entries)."""
    return {name: getattr(self, name) for name in MEASUREMENT_NAMES}


#: What one hop measured: one attribute per :data:`MEASUREMENTS` entry, defaulting to its initial value
#: as Python reads it; ``HopMeasurement.of_hop(record)`` reads a finished hop record.
HopMeasurement = dataclasses.make_dataclass(
    "HopMeasurement",
    [(m.name, m.python_type, dataclasses.field(default=m.read(m.initial))) for m in MEASUREMENTS],
    namespace={"of_hop": classmethod(_of_hop), "as_info": _as_info},
)
HopMeasurement.__module__ = __name__  # pickled by reference, as a class written here would be
HopMeasurement.__doc__ = _measurement_doc()


def info_doc() -> str:
    """The env docstring's list of the hop measurements in ``info`` (one line each)."""
    return "\n".join(f"    - ``{m.name}`` ({m.unit}): {m.doc}" for m in MEASUREMENTS)


def terminations_doc() -> str:
    """The env docstring's list of the terminations (one line each)."""
    return "\n".join(f"    - ``\"{t.name}\"``: {t.doc}" for t in TERMINATIONS)
