"""Metrics of one episode, computed from its per-hop log.

A log holds one row per hop (apex to apex). The columns the metrics read:

- ``target_speed`` (m/s): the target of the hop; a *segment* is a run of hops with the same target.
- ``forward_speed`` (m/s): the speed at the apex that ends the hop.
- ``sweep_angle`` (rad): touchdown + liftoff angle magnitudes of the hop's stance.
- ``theta_max`` (rad): the largest touchdown angle the strategy allows at the hop's target.
- ``asymmetry`` (rad): liftoff angle minus touchdown angle.
- ``stance_time`` (s) and ``desired_stance_time`` (s): measured, and what the policy sized the spring
  for (a symmetric stance, ``2 L0 sin(theta) / u``).
- ``touchdown_angle`` and ``commanded_touchdown_angle`` (rad): landed, and asked for.
- ``contact_dropouts``: stance physics steps without a foot-floor contact.
- ``action_clipped`` (0 or 1): the env clipped the hop's action to its action space (what it can and
  cannot see: the Action Space section of :class:`slip_env.hopper.SlipHopperEnv`).
- the loads (:data:`LOAD_METRIC_NAMES`): ``peak_vertical_grf_n`` and ``peak_grf_body_weights`` (their
  ratio is the robot's weight), ``mean_vertical_grf_n``, ``touchdown_impact_n``, ``cost_of_transport``,
  ``leg_positive_work_j`` and ``hip_positive_work_j`` (the hop measurements of the env's Info section).

Every metric is a plain function of numpy arrays, so it can be checked against hand-made logs.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping

import numpy as np

#: The tracking metrics, in report order (the report's first table).
TRACKING_METRIC_NAMES: tuple[str, ...] = (
    "speed_rmse",
    "speed_rmse_settled",
    "steady_state_error",
    "overshoot",
    "speed_alternation",
    "top_speed",
    "sweep_utilisation",
    "asymmetry",
    "stance_time_error",
    "touchdown_angle_error",
    "touchdown_angle_error_max",
    "contact_dropouts",
    "action_clipped_hops",
    "falls",
)
#: The loads metrics (the report's loads table): peak vertical GRF in body weights (median and largest
#: hop), the stance-averaged vertical GRF and the landing transient's peak in body weights (medians), the
#: mechanical cost of transport and the positive actuator work per hop, J (means over hops).
LOAD_METRIC_NAMES: tuple[str, ...] = (
    "peak_grf_median",
    "peak_grf_max",
    "mean_grf_median",
    "touchdown_impact_median",
    "cost_of_transport",
    "positive_work",
)
#: The metric names of ``metrics.json``, in report order.
METRIC_NAMES: tuple[str, ...] = (*TRACKING_METRIC_NAMES, *LOAD_METRIC_NAMES)


@dataclasses.dataclass(frozen=True)
class MetricSettings:
    """How the segment-based metrics read a log.

    ``settle_hops``: hops after a target change excluded from the settled RMSE.
    ``steady_window_hops``: the last hops of a segment that define its steady state.
    ``top_speed_tolerance``: relative speed error a segment's steady state may have to count as held.
    """

    settle_hops: int = 8
    steady_window_hops: int = 5
    top_speed_tolerance: float = 0.1


def segments(target_speed: np.ndarray) -> list[tuple[int, int]]:
    """Half-open index ranges ``[start, end)`` of consecutive hops sharing one target speed."""
    target_speed = np.asarray(target_speed, dtype=float)
    if target_speed.size == 0:
        return []
    changes = np.flatnonzero(np.diff(target_speed) != 0) + 1
    bounds = np.concatenate(([0], changes, [target_speed.size]))
    return [(int(a), int(b)) for a, b in zip(bounds[:-1], bounds[1:], strict=True)]


def speed_rmse(forward_speed: np.ndarray, target_speed: np.ndarray) -> float:
    """Root-mean-square of ``forward_speed - target_speed`` over every hop (m/s); NaN for no hops."""
    error = np.asarray(forward_speed, float) - np.asarray(target_speed, float)
    return float(np.sqrt(np.mean(error**2))) if error.size else float("nan")


def speed_rmse_settled(forward_speed: np.ndarray, target_speed: np.ndarray, settle_hops: int) -> float:
    """Speed RMSE (m/s) over the hops at least ``settle_hops`` after the start of their segment."""
    forward_speed = np.asarray(forward_speed, float)
    target_speed = np.asarray(target_speed, float)
    keep = np.zeros(target_speed.size, dtype=bool)
    for start, end in segments(target_speed):
        keep[start + settle_hops : end] = True
    return speed_rmse(forward_speed[keep], target_speed[keep])


def steady_state_error(forward_speed: np.ndarray, target_speed: np.ndarray, window_hops: int) -> float:
    """Mean over segments of ``|mean speed over the segment's last window_hops hops - target|`` (m/s).

    Segments shorter than the window are skipped; NaN when none is long enough.
    """
    forward_speed = np.asarray(forward_speed, float)
    target_speed = np.asarray(target_speed, float)
    errors = [
        abs(float(np.mean(forward_speed[end - window_hops : end])) - target_speed[start])
        for start, end in segments(target_speed)
        if end - start >= window_hops
    ]
    return float(np.mean(errors)) if errors else float("nan")


def overshoot(forward_speed: np.ndarray, target_speed: np.ndarray) -> float:
    """Largest speed above target (m/s) in any segment entered by a step *up*; 0 if never above."""
    forward_speed = np.asarray(forward_speed, float)
    target_speed = np.asarray(target_speed, float)
    worst = 0.0
    previous_target = None
    for start, end in segments(target_speed):
        target = target_speed[start]
        if previous_target is not None and target > previous_target:
            worst = max(worst, float(np.max(forward_speed[start:end] - target)))
        previous_target = target
    return worst


def speed_alternation(forward_speed: np.ndarray, target_speed: np.ndarray, settle_hops: int) -> float:
    """Amplitude (m/s) of the hop-to-hop speed alternation over the settled hops.

    RMS over every settled hop (at least ``settle_hops`` into its segment, with a settled hop on
    each side) of ``(u[i+1] - 2 u[i] + u[i-1]) / 4``: a speed that alternates ``u_mean +- a`` gives
    ``a``, while a steady speed or a steady acceleration gives 0. Why: a period-two oscillation is
    invisible in the steady-state error and only partly in the RMSE. NaN when no hop qualifies.
    """
    forward_speed = np.asarray(forward_speed, float)
    target_speed = np.asarray(target_speed, float)
    halves: list[np.ndarray] = []
    for start, end in segments(target_speed):
        settled = forward_speed[start + settle_hops : end]
        if settled.size >= 3:
            halves.append((settled[2:] - 2.0 * settled[1:-1] + settled[:-2]) / 4.0)
    if not halves:
        return float("nan")
    values = np.concatenate(halves)
    return float(np.sqrt(np.mean(values**2)))


def top_speed(
    forward_speed: np.ndarray,
    target_speed: np.ndarray,
    fell: bool,
    window_hops: int,
    tolerance: float,
) -> float:
    """Highest target speed (m/s) held: a complete segment whose steady state is within tolerance.

    A segment is complete unless the episode fell during it (a fall ends the last segment early).
    Its steady state is the mean speed over its last ``window_hops`` hops, held when within
    ``tolerance * target`` of the target. 0 when no segment was held.
    """
    forward_speed = np.asarray(forward_speed, float)
    target_speed = np.asarray(target_speed, float)
    spans = segments(target_speed)
    if fell and spans:
        spans = spans[:-1]
    held = [
        float(target_speed[start])
        for start, end in spans
        if end - start >= window_hops
        and abs(float(np.mean(forward_speed[end - window_hops : end])) - target_speed[start])
        <= tolerance * target_speed[start]
    ]
    return max(held, default=0.0)


def sweep_utilisation(sweep_angle: np.ndarray, theta_max: np.ndarray) -> float:
    """Mean of achieved sweep over twice the allowed maximum touchdown angle (1 = full use)."""
    ratio = np.asarray(sweep_angle, float) / (2.0 * np.asarray(theta_max, float))
    return float(np.mean(ratio)) if ratio.size else float("nan")


def mean_abs_asymmetry(asymmetry: np.ndarray) -> float:
    """Mean ``|liftoff angle - touchdown angle|`` (rad)."""
    asymmetry = np.asarray(asymmetry, float)
    return float(np.mean(np.abs(asymmetry))) if asymmetry.size else float("nan")


def stance_time_error(stance_time: np.ndarray, desired_stance_time: np.ndarray) -> float:
    """Mean relative stance-time error ``|Ts - Ts_desired| / Ts_desired`` (dimensionless)."""
    stance_time = np.asarray(stance_time, float)
    desired = np.asarray(desired_stance_time, float)
    return float(np.mean(np.abs(stance_time - desired) / desired)) if desired.size else float("nan")


def touchdown_angle_error(touchdown_angle: np.ndarray, commanded_touchdown_angle: np.ndarray) -> tuple[float, float]:
    """Median and max of ``|landed - commanded|`` touchdown angle (rad); NaN for no hops."""
    error = np.abs(np.asarray(touchdown_angle, float) - np.asarray(commanded_touchdown_angle, float))
    return (float(np.median(error)), float(np.max(error))) if error.size else (float("nan"), float("nan"))


def body_weight_n(log: Mapping[str, np.ndarray]) -> float:
    """The robot's weight (N) a log's GRF columns were divided by: ``peak_vertical_grf_n / peak_grf_body_weights``
    of its hops with a measured, non-zero peak (NaN if none; a stance shorter than the landing transient has a
    zero peak after it)."""
    peak_n, peak_bw = np.asarray(log["peak_vertical_grf_n"], float), np.asarray(log["peak_grf_body_weights"], float)
    usable = np.isfinite(peak_bw) & (peak_bw > 0)
    return float(np.median(peak_n[usable] / peak_bw[usable])) if usable.any() else float("nan")


def load_metrics(log: Mapping[str, np.ndarray]) -> dict[str, float]:
    """The :data:`LOAD_METRIC_NAMES` of a log's measured hops (NaN each for a log without the loads columns)."""
    if "peak_grf_body_weights" not in log:
        return dict.fromkeys(LOAD_METRIC_NAMES, float("nan"))
    peak_bw = np.asarray(log["peak_grf_body_weights"], float)
    weight_n = body_weight_n(log)
    mean_bw = np.asarray(log["mean_vertical_grf_n"], float) / weight_n
    impact_bw = np.asarray(log["touchdown_impact_n"], float) / weight_n
    positive = np.asarray(log["leg_positive_work_j"], float) + np.asarray(log["hip_positive_work_j"], float)

    def of(reduce, values: np.ndarray) -> float:
        values = values[np.isfinite(values)]
        return float(reduce(values)) if values.size else float("nan")

    return {
        "peak_grf_median": of(np.median, peak_bw),
        "peak_grf_max": of(np.max, peak_bw),
        "mean_grf_median": of(np.median, mean_bw),
        "touchdown_impact_median": of(np.median, impact_bw),
        "cost_of_transport": of(np.mean, np.asarray(log["cost_of_transport"], float)),
        "positive_work": of(np.mean, positive),
    }


def episode_metrics(
    log: Mapping[str, np.ndarray], fell: bool, settings: MetricSettings | None = None
) -> dict[str, float]:
    """Every metric of :data:`METRIC_NAMES` for one episode's log; ``falls`` is 1.0 or 0.0.

    Hops without measurements (the NaN row of a hop that ended in a fall) are left out, except from
    ``action_clipped_hops``, the number of hops whose action the env clipped: the clip happened
    before the hop, whatever the hop did (NaN for a log without the column).
    """
    settings = settings or MetricSettings()
    clipped_hops = (
        float(np.sum(np.asarray(log["action_clipped"], float) > 0)) if "action_clipped" in log else float("nan")
    )
    # A hop that ended in a fall has no apex: its measurements are NaN and it counts only as a fall.
    measured = np.isfinite(np.asarray(log["forward_speed"], float)) & np.isfinite(np.asarray(log["stance_time"], float))
    log = {name: np.asarray(values, float)[measured] for name, values in log.items()}
    speed, target = log["forward_speed"], log["target_speed"]
    landed_median, landed_max = (
        touchdown_angle_error(log["touchdown_angle"], log["commanded_touchdown_angle"])
        if "commanded_touchdown_angle" in log
        else (float("nan"), float("nan"))
    )
    return {
        "speed_rmse": speed_rmse(speed, target),
        "speed_rmse_settled": speed_rmse_settled(speed, target, settings.settle_hops),
        "steady_state_error": steady_state_error(speed, target, settings.steady_window_hops),
        "overshoot": overshoot(speed, target),
        "speed_alternation": speed_alternation(speed, target, settings.settle_hops),
        "top_speed": top_speed(speed, target, fell, settings.steady_window_hops, settings.top_speed_tolerance),
        "sweep_utilisation": sweep_utilisation(log["sweep_angle"], log["theta_max"]),
        "asymmetry": mean_abs_asymmetry(log["asymmetry"]),
        "stance_time_error": stance_time_error(log["stance_time"], log["desired_stance_time"]),
        "touchdown_angle_error": landed_median,
        "touchdown_angle_error_max": landed_max,
        "contact_dropouts": float(np.sum(log["contact_dropouts"])) if "contact_dropouts" in log else float("nan"),
        "action_clipped_hops": clipped_hops,
        "falls": 1.0 if fell else 0.0,
        **load_metrics(log),
    }


def aggregate(per_seed: list[dict[str, float]]) -> dict[str, dict[str, float]]:
    """metric -> {"mean", "std"} over seeds (population std; NaN-ignoring; ``falls`` summed too)."""
    result: dict[str, dict[str, float]] = {}
    for name in METRIC_NAMES:
        values = np.array([m[name] for m in per_seed], dtype=float)
        finite = values[np.isfinite(values)]
        mean = float(np.mean(finite)) if finite.size else float("nan")
        std = float(np.std(finite)) if finite.size else float("nan")
        result[name] = {"mean": mean, "std": std}
    result["falls"]["total"] = float(sum(m["falls"] for m in per_seed))
    maxima = [m["touchdown_angle_error_max"] for m in per_seed if np.isfinite(m["touchdown_angle_error_max"])]
    result["touchdown_angle_error_max"]["max"] = float(max(maxima)) if maxima else float("nan")
    result["contact_dropouts"]["total"] = float(np.nansum([m["contact_dropouts"] for m in per_seed]))
    result["action_clipped_hops"]["total"] = float(np.nansum([m["action_clipped_hops"] for m in per_seed]))
    return result
