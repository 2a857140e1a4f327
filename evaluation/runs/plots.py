"""Figures like the paper's 7 to 9, from per-hop logs (one seed per policy)."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from evaluation.runs.run_spec import RunLog
from evaluation.shared.metrics import body_weight_n


def _per_hop_panels(
    logs: list[RunLog], path: Path, ylabel: str, draw: Callable[[Axes, dict[str, np.ndarray]], None],
    legend_loc: str = "upper left",
) -> None:
    """One panel per run, hop on the x axis; ``draw`` plots a run's columns into its panel."""
    fig = Figure(figsize=(9, 2.6 * len(logs)))
    axes = fig.subplots(len(logs), 1, sharex=True, squeeze=False)
    for ax, log in zip(axes[:, 0], logs, strict=True):
        draw(ax, log.columns)
        ax.set_ylabel(ylabel)
        end = f", fell ({log.termination})" if log.fell else ""
        ax.set_title(f"{log.spec.policy}, seed {log.spec.seed}{end}", fontsize=9)
        ax.legend(loc=legend_loc, fontsize=8)
    axes[-1, 0].set_xlabel("hop")
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def plot_speed_tracking(logs: list[RunLog], path: Path) -> None:
    """Forward speed at each apex against the target (the paper's Figure 7)."""

    def draw(ax: Axes, c: dict[str, np.ndarray]) -> None:
        ax.step(c["hop"], c["target_speed"], where="post", color="k", lw=1, label="target")
        ax.plot(c["hop"], c["forward_speed"], ".-", ms=3, lw=0.8, label="measured")

    _per_hop_panels(logs, path, "speed (m/s)", draw)


def plot_sweep_angle(logs: list[RunLog], path: Path) -> None:
    """Sweep angle per hop and the allowed maximum 2 theta_max (the paper's Figures 8a and 9b)."""

    def draw(ax: Axes, c: dict[str, np.ndarray]) -> None:
        ax.plot(c["hop"], np.degrees(c["sweep_angle"]), ".-", ms=3, lw=0.8, label="sweep")
        ax.plot(c["hop"], np.degrees(2 * c["theta_max"]), "k--", lw=1, label="2 theta_max")
        ax.plot(c["hop"], np.degrees(c["asymmetry"]), ".", ms=2, label="asymmetry")

    _per_hop_panels(logs, path, "angle (deg)", draw)


def plot_stance_time(logs: list[RunLog], path: Path) -> None:
    """Measured stance time against the desired one (the paper's Figure 8c, d)."""

    def draw(ax: Axes, c: dict[str, np.ndarray]) -> None:
        ax.plot(c["hop"], 1e3 * c["desired_stance_time"], "k-", lw=1, label="desired")
        ax.plot(c["hop"], 1e3 * c["stance_time"], ".-", ms=3, lw=0.8, label="measured")

    _per_hop_panels(logs, path, "stance time (ms)", draw, legend_loc="upper right")


def plot_stiffness(logs: list[RunLog], path: Path) -> None:
    """Stiffness applied against the speed at the apex before the hop (the paper's Figure 9a)."""
    fig = Figure(figsize=(7, 4.5))
    ax = fig.subplots()
    for log in logs:
        c = log.columns
        apex_speed = np.concatenate(([c["target_speed"][0]], c["forward_speed"][:-1])) if log.hops else []
        ax.plot(apex_speed, c["stiffness"] / 1e3, ".", ms=4, label=log.spec.policy)
    ax.set_xlabel("forward speed at apex (m/s)")
    ax.set_ylabel("stiffness applied (kN/m)")
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def plot_loads(logs: list[RunLog], path: Path) -> None:
    """Loads against speed, one row per policy: peak and stance-mean vertical GRF in body weights with the
    impulse balance's mean force ``m g T_hop / T_stance`` (the line: what any stance of that duration must
    average), and the mechanical cost of transport."""
    fig = Figure(figsize=(10, 3.0 * len(logs)))
    axes = fig.subplots(len(logs), 2, squeeze=False)
    for (grf_ax, cot_ax), log in zip(axes, logs, strict=True):
        c = log.columns
        speed = c["forward_speed"]
        mean_bw = c["mean_vertical_grf_n"] / body_weight_n(c)
        balance_bw = c["hop_duration_s"] / c["stance_time"]
        order = np.argsort(speed)
        grf_ax.plot(speed, c["peak_grf_body_weights"], ".", ms=3, label="peak")
        grf_ax.plot(speed, mean_bw, ".", ms=3, label="stance mean")
        grf_ax.plot(speed[order], balance_bw[order], "k-", lw=0.8, label="m g T_hop / T_stance")
        grf_ax.set_ylabel("vertical GRF (BW)")
        cot_ax.plot(speed, c["cost_of_transport"], ".", ms=3, color="tab:green")
        cot_ax.set_ylabel("cost of transport")
        end = f", fell ({log.termination})" if log.fell else ""
        for ax in (grf_ax, cot_ax):
            ax.set_title(f"{log.spec.policy}, seed {log.spec.seed}{end}", fontsize=9)
            ax.set_xlabel("forward speed at apex (m/s)")
            ax.grid(alpha=0.3)
        grf_ax.legend(loc="upper left", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


PLOTS = {
    "speed_tracking.png": plot_speed_tracking,
    "sweep_angle.png": plot_sweep_angle,
    "stance_time.png": plot_stance_time,
    "stiffness.png": plot_stiffness,
    "loads.png": plot_loads,
}


def write_plots(logs: list[RunLog], out_dir: Path) -> list[Path]:
    """Write every figure of :data:`PLOTS` for the first seed of each policy into ``out_dir``."""
    first_seed: dict[str, RunLog] = {}
    for log in logs:
        first_seed.setdefault(log.spec.policy, log)
    chosen = list(first_seed.values())
    paths = []
    for name, plot in PLOTS.items():
        path = out_dir / name
        plot(chosen, path)
        paths.append(path)
    return paths

