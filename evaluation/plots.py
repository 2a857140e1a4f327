"""Figures like the paper's 7 to 9, from per-hop logs (one seed per policy)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from evaluation.runner import RunLog  # noqa: E402


def _grid(count: int) -> tuple[plt.Figure, np.ndarray]:
    fig, axes = plt.subplots(count, 1, figsize=(9, 2.6 * count), sharex=True, squeeze=False)
    return fig, axes[:, 0]


def plot_speed_tracking(logs: list[RunLog], path: Path) -> None:
    """Forward speed at each apex against the target (the paper's Figure 7)."""
    fig, axes = _grid(len(logs))
    for ax, log in zip(axes, logs, strict=True):
        c = log.columns
        ax.step(c["hop"], c["target_speed"], where="post", color="k", lw=1, label="target")
        ax.plot(c["hop"], c["forward_speed"], ".-", ms=3, lw=0.8, label="measured")
        ax.set_ylabel("speed (m/s)")
        end = f", fell ({log.termination})" if log.fell else ""
        ax.set_title(f"{log.spec.policy}, seed {log.spec.seed}{end}", fontsize=9)
        ax.legend(loc="upper left", fontsize=8)
    axes[-1].set_xlabel("hop")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_sweep_angle(logs: list[RunLog], path: Path) -> None:
    """Sweep angle per hop and the allowed maximum 2 theta_max (the paper's Figures 8a and 9b)."""
    fig, axes = _grid(len(logs))
    for ax, log in zip(axes, logs, strict=True):
        c = log.columns
        ax.plot(c["hop"], np.degrees(c["sweep_angle"]), ".-", ms=3, lw=0.8, label="sweep")
        ax.plot(c["hop"], np.degrees(2 * c["theta_max"]), "k--", lw=1, label="2 theta_max")
        ax.plot(c["hop"], np.degrees(c["asymmetry"]), ".", ms=2, label="asymmetry")
        ax.set_ylabel("angle (deg)")
        ax.set_title(f"{log.spec.policy}, seed {log.spec.seed}", fontsize=9)
        ax.legend(loc="upper left", fontsize=8)
    axes[-1].set_xlabel("hop")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_stance_time(logs: list[RunLog], path: Path) -> None:
    """Measured stance time against the desired one (the paper's Figure 8c, d)."""
    fig, axes = _grid(len(logs))
    for ax, log in zip(axes, logs, strict=True):
        c = log.columns
        ax.plot(c["hop"], 1e3 * c["desired_stance_time"], "k-", lw=1, label="desired")
        ax.plot(c["hop"], 1e3 * c["stance_time"], ".-", ms=3, lw=0.8, label="measured")
        ax.set_ylabel("stance time (ms)")
        ax.set_title(f"{log.spec.policy}, seed {log.spec.seed}", fontsize=9)
        ax.legend(loc="upper right", fontsize=8)
    axes[-1].set_xlabel("hop")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_stiffness(logs: list[RunLog], path: Path) -> None:
    """Stiffness applied against the speed at the apex before the hop (the paper's Figure 9a)."""
    fig, ax = plt.subplots(figsize=(7, 4.5))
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
    plt.close(fig)


PLOTS = {
    "speed_tracking.png": plot_speed_tracking,
    "sweep_angle.png": plot_sweep_angle,
    "stance_time.png": plot_stance_time,
    "stiffness.png": plot_stiffness,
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

