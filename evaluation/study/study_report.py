"""Tables of the numerical stiffness study: the CSV of every point and the ``errors.md`` error table."""

from __future__ import annotations

import csv
import dataclasses
import math
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from evaluation.study.study_config import StudyInputs
from evaluation.study.study_points import REFERENCES, TABLE_ESTIMATES, StudyPoint

ESTIMATE_LABELS = {"tmm": "TMM", "tmm_implicit": "TMM-implicit", "hmm": "HMM", "table": "table"}
REFERENCE_LABELS = {"time": "K_time", "symmetric": "K_sym"}


def write_points_csv(points: Sequence[StudyPoint], path: Path) -> None:
    """Write one CSV row per study point (columns: the :class:`StudyPoint` fields)."""
    names = [f.name for f in dataclasses.fields(StudyPoint)]
    with path.open("w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(names)
        for point in points:
            writer.writerow([_format_cell(getattr(point, name)) for name in names])


def _format_cell(value: object) -> object:
    if isinstance(value, float):
        return "nan" if math.isnan(value) else repr(value)
    return value


def relative_errors(points: Sequence[StudyPoint], estimate: str, criterion: str) -> np.ndarray:
    """``(K_estimate - K_reference) / K_reference`` per point (NaN where either is missing)."""
    return np.array(
        [(p.estimate(estimate, criterion) - p.reference(criterion)) / p.reference(criterion) for p in points]
    )


def _percent(value: float) -> str:
    return "n/a" if not math.isfinite(value) else f"{100.0 * value:+.1f} %"


def _band_row(points: Sequence[StudyPoint], estimate: str, criterion: str, band: tuple[float, float]) -> str:
    low, high = band
    in_band = [p for p in points if low <= p.forward_speed_m_per_s <= high]
    errors = relative_errors(in_band, estimate, criterion)
    finite = errors[np.isfinite(errors)]
    missing = len(errors) - len(finite)
    band_label = f"{low:g}-{high:g}"
    if finite.size == 0:
        labels = f"| {ESTIMATE_LABELS[estimate]} | {REFERENCE_LABELS[criterion]} | {band_label}"
        return f"{labels} | 0 | n/a | n/a | n/a | n/a |"
    magnitude = np.abs(finite)
    signed_range = f"{_percent(float(finite.min()))} .. {_percent(float(finite.max()))}"
    count = f"{finite.size}" + (f" (+{missing} n/a)" if missing else "")
    return (
        f"| {ESTIMATE_LABELS[estimate]} | {REFERENCE_LABELS[criterion]} | {band_label} | {count} | "
        f"{100 * magnitude.max():.1f} % | {100 * np.median(magnitude):.1f} % | {_percent(float(np.median(finite)))} | "
        f"{signed_range} |"
    )


def errors_markdown(points: Sequence[StudyPoint], inputs: StudyInputs) -> str:
    """The ``errors.md`` text: relative stiffness errors per speed band, one table per speed curve."""
    robot, study = inputs.robot, inputs.study
    lines = [
        "# Stiffness estimates vs the exact numerical stiffness",
        "",
        f"Robot: m = {robot.mass_kg:g} kg, L0 = {robot.leg_rest_length_m:g} m, g = {robot.gravity_m_per_s2:g} m/s^2; "
        f"touchdown vertical speed vy0 = {study.vertical_speed_m_per_s:g} m/s; Newton tolerance "
        f"{study.newton_rtol:g} (relative residual).",
        "Error = (K_estimate - K_numerical) / K_numerical. K_time: exact stance lasts Ts0 = 2 L0 sin(theta0) / u; "
        "K_sym: exact stance lifts off at +theta0. Speed bands are inclusive, in m/s; n = points with both values. "
        "table: the tabulated exact stiffness (slip_model/data/stiffness_table.npz), its K_time table against "
        "K_time and its K_sym table against K_sym.",
        "",
    ]
    curves = {
        "strategy": (
            "Touchdown angle from the strategy (paper Figure 2: arcsin(u Ts_specify / 2 L0), capped by theta_max)"
        ),
        "fixed": f"Fixed touchdown angle {study.fixed_touchdown_angle_deg:g} deg",
    }
    for curve, title in curves.items():
        curve_points = [p for p in points if p.sweep == "speed" and p.curve == curve]
        if not curve_points:
            continue
        lines += [
            f"## {title}",
            "",
            "| estimate | vs | speed band (m/s) | n | max abs | median abs | median signed | signed range |",
            "|---|---|---|---|---|---|---|---|",
        ]
        for estimate in TABLE_ESTIMATES:
            for criterion in REFERENCES:
                for band in study.error_bands_m_per_s:
                    lines.append(_band_row(curve_points, estimate, criterion, band))
        failures = [p for p in curve_points if p.note]
        if failures:
            lines += ["", "Points with notes (failures kept as n/a):", ""]
            lines += [f"- u = {p.forward_speed_m_per_s:g} m/s, theta0 = {p.touchdown_angle_deg:.2f} deg: {p.note}"
                      for p in failures]
        lines.append("")
    return "\n".join(lines)
