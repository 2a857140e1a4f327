"""One point of the numerical stiffness study: every estimate, both numerical references, and their costs.

A point is a touchdown ``(touchdown_angle, forward_speed, vertical_speed)`` of the configured robot.
Failures (no numerical solution, a closed form outside its range, an estimate whose stance does not
lift off) are kept as NaN plus a note, never dropped, so that the CSV shows every point asked for.
"""

from __future__ import annotations

import dataclasses
import math

from slip_model.params import RobotConfig
from slip_model.stance import (
    NoStanceSolutionError,
    StiffnessConvergenceError,
    StiffnessSolution,
    numerical_stiffness,
    simulate_stance,
    vertical_stiffness_of_stance,
)
from slip_model.stiffness import hmm_stiffness, tmm_implicit_stiffness, tmm_stiffness
from slip_model.table import table_stiffness

NAN = math.nan
#: The closed-form estimates compared, by name.
ESTIMATES = ("tmm", "tmm_implicit", "hmm")
#: Every estimate in the error table: the closed forms, then the tabulated exact stiffness (its
#: ``K_time`` table compared with K_time, its ``K_sym`` table with K_sym).
TABLE_ESTIMATES = (*ESTIMATES, "table")
#: The numerical references, by criterion.
REFERENCES = ("time", "symmetric")


@dataclasses.dataclass(frozen=True)
class StudyPoint:
    """All results at one touchdown. Stiffness in N/m, times in s, angles in deg (for the report).

    ``iterations_<criterion>_from_<estimate>`` counts Newton updates (-1: the search failed);
    ``stance_time_error_<estimate>`` is ``(Ts(K_estimate) - Ts0) / Ts0`` of the exact stance (NaN if it
    does not lift off); ``note`` lists what failed.
    """

    sweep: str
    curve: str
    forward_speed_m_per_s: float
    touchdown_angle_deg: float
    vertical_speed_m_per_s: float
    nominal_stance_time_s: float
    k_time: float
    k_sym: float
    k_tmm: float
    k_tmm_implicit: float
    k_hmm: float
    k_vert: float
    k_table_time: float
    k_table_sym: float
    iterations_time_from_tmm: int
    iterations_time_from_hmm: int
    iterations_sym_from_tmm: int
    iterations_sym_from_hmm: int
    stance_time_error_tmm: float
    stance_time_error_tmm_implicit: float
    stance_time_error_hmm: float
    note: str

    def estimate(self, name: str, criterion: str = "time") -> float:
        """Stiffness of an estimate (``"tmm"``, ``"tmm_implicit"``, ``"hmm"``, ``"table"``), N/m.

        ``criterion`` picks the table's ``K_time`` or ``K_sym``; the closed forms have one value.
        """
        if name == "table":
            return self.k_table_time if criterion == "time" else self.k_table_sym
        return getattr(self, f"k_{name}")

    def reference(self, criterion: str) -> float:
        """The numerical stiffness for ``"time"`` or ``"symmetric"``, N/m."""
        return self.k_time if criterion == "time" else self.k_sym


def _solve(
    robot: RobotConfig, angle: float, speed: float, vy: float, criterion: str, initial: float, rtol: float
) -> StiffnessSolution | str:
    if not math.isfinite(initial):
        return f"{criterion}: no initial value"
    try:
        return numerical_stiffness(
            robot.mass_kg,
            robot.leg_rest_length_m,
            angle,
            speed,
            vy,
            gravity=robot.gravity_m_per_s2,
            criterion=criterion,
            initial=initial,
            rtol=rtol,
            method="scipy",  # Figure 6a counts the paper's Newton updates, which only the scipy path takes
        )
    except (NoStanceSolutionError, StiffnessConvergenceError) as exc:
        return f"{criterion}: {type(exc).__name__}"


def _closed_form(function, robot: RobotConfig, angle: float, speed: float, vy: float) -> float:
    try:
        return float(function(robot.mass_kg, robot.leg_rest_length_m, angle, speed, vy, gravity=robot.gravity_m_per_s2))
    except ValueError:
        return NAN


def evaluate_point(
    robot: RobotConfig, sweep: str, curve: str, touchdown_angle: float, forward_speed: float, vertical_speed: float,
    *, rtol: float,
) -> StudyPoint:
    """Compute every estimate and reference at one touchdown (angle in rad, speeds in m/s)."""
    angle, speed, vy = touchdown_angle, forward_speed, vertical_speed
    mass, leg, gravity = robot.mass_kg, robot.leg_rest_length_m, robot.gravity_m_per_s2
    nominal = 2.0 * leg * math.sin(angle) / speed
    notes: list[str] = []
    estimates = {
        "tmm": _closed_form(tmm_stiffness, robot, angle, speed, vy),
        "tmm_implicit": _closed_form(tmm_implicit_stiffness, robot, angle, speed, vy),
        "hmm": _closed_form(hmm_stiffness, robot, angle, speed, vy),
    }
    for name, value in estimates.items():
        if math.isnan(value):
            notes.append(f"{name}: out of range")

    tables = {}
    for criterion in REFERENCES:
        value, reason = table_stiffness(mass, leg, angle, speed, vy, gravity=gravity, criterion=criterion,
                                        return_reason=True)
        tables[criterion] = value
        if reason != "ok":
            notes.append(f"table {criterion}: {reason}")

    references: dict[str, float] = {}
    iterations: dict[str, int] = {}
    for criterion, short in (("time", "time"), ("symmetric", "sym")):
        for start in ("tmm", "hmm"):
            outcome = _solve(robot, angle, speed, vy, criterion, estimates[start], rtol)
            if isinstance(outcome, str):
                iterations[f"{short}_from_{start}"] = -1
                if start == "tmm":
                    notes.append(outcome)
                continue
            iterations[f"{short}_from_{start}"] = outcome.iterations
            references.setdefault(criterion, outcome.stiffness)

    k_vert = NAN
    if "time" in references:
        stance = simulate_stance(mass, leg, references["time"], angle, speed, vy, gravity=gravity, dense_output=True)
        try:
            k_vert = vertical_stiffness_of_stance(stance, leg)
        except ValueError:
            notes.append("k_vert: undefined")

    errors: dict[str, float] = {}
    for name, value in estimates.items():
        errors[name] = NAN
        if math.isfinite(value):
            stance = simulate_stance(mass, leg, value, angle, speed, vy, gravity=gravity)
            if stance.is_liftoff:
                errors[name] = (stance.stance_time - nominal) / nominal
            else:
                notes.append(f"{name} stance: {stance.outcome.value}")

    return StudyPoint(
        sweep=sweep,
        curve=curve,
        forward_speed_m_per_s=speed,
        touchdown_angle_deg=math.degrees(angle),
        vertical_speed_m_per_s=vy,
        nominal_stance_time_s=nominal,
        k_time=references.get("time", NAN),
        k_sym=references.get("symmetric", NAN),
        k_tmm=estimates["tmm"],
        k_tmm_implicit=estimates["tmm_implicit"],
        k_hmm=estimates["hmm"],
        k_vert=k_vert,
        k_table_time=tables["time"],
        k_table_sym=tables["symmetric"],
        iterations_time_from_tmm=iterations["time_from_tmm"],
        iterations_time_from_hmm=iterations["time_from_hmm"],
        iterations_sym_from_tmm=iterations["sym_from_tmm"],
        iterations_sym_from_hmm=iterations["sym_from_hmm"],
        stance_time_error_tmm=errors["tmm"],
        stance_time_error_tmm_implicit=errors["tmm_implicit"],
        stance_time_error_hmm=errors["hmm"],
        note="; ".join(notes),
    )
