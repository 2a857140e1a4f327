"""PNG figures of the numerical stiffness study (the paper's Figures 5 and 6), via matplotlib's object API."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import matplotlib
import numpy as np
from matplotlib.figure import Figure

from evaluation.study.study_points import StudyPoint

_SERIES = (
    ("k_time", "numerical K_time", "tab:blue", "-"),
    ("k_sym", "numerical K_sym", "tab:cyan", "-"),
    ("k_tmm", "TMM", "tab:red", "-"),
    ("k_tmm_implicit", "TMM-implicit", "tab:orange", "--"),
    ("k_hmm", "HMM", "tab:green", "-."),
    ("k_vert", "K_vert (from K_time stance)", "tab:pink", ":"),
    ("k_table_time", "table K_time", "k", "none"),
)


def _column(points: Sequence[StudyPoint], name: str) -> np.ndarray:
    return np.array([getattr(p, name) for p in points], dtype=float)


def _select(points: Sequence[StudyPoint], sweep: str, curve: str | None = None) -> list[StudyPoint]:
    return [p for p in points if p.sweep == sweep and (curve is None or p.curve == curve)]


def _stiffness_vs(ax, points: Sequence[StudyPoint], x_name: str, x_label: str, title: str) -> None:
    x = _column(points, x_name)
    for name, label, color, style in _SERIES:
        # The table is drawn as open circles over the numerical curve it approximates.
        marker = "o" if style == "none" else "."
        ax.plot(x, _column(points, name) / 1e3, linestyle=style, color=color, marker=marker,
                fillstyle="none" if style == "none" else "full", label=label)
    ax.set_xlabel(x_label)
    ax.set_ylabel("leg stiffness (kN/m)")
    ax.set_title(title)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7)


def plot_figure5(points: Sequence[StudyPoint], out_dir: Path, *, fixed_angle_deg: float) -> list[Path]:
    """Stiffness vs forward speed (both curves, plus a low-speed zoom), vs touchdown angle, vs vy0."""
    paths = []
    for curve, title in (("strategy", "touchdown angle from strategy"), ("fixed", f"theta0 = {fixed_angle_deg:g} deg")):
        selected = _select(points, "speed", curve)
        if not selected:
            continue
        fig = Figure(figsize=(12, 4.5))
        ax_all, ax_zoom = fig.subplots(1, 2)
        _stiffness_vs(ax_all, selected, "forward_speed_m_per_s", "forward speed u (m/s)", f"Fig. 5a: {title}")
        low = [p for p in selected if p.forward_speed_m_per_s <= 5.0]
        _stiffness_vs(ax_zoom, low, "forward_speed_m_per_s", "forward speed u (m/s)", "Fig. 5b: u <= 5 m/s")
        paths.append(_save(fig, out_dir / f"fig5ab_stiffness_vs_speed_{curve}.png"))

    angle_points = _select(points, "angle")
    if angle_points:
        fig = Figure(figsize=(7, 4.5))
        ax = fig.subplots()
        speeds = sorted({p.forward_speed_m_per_s for p in angle_points})
        colors = matplotlib.colormaps["viridis"](np.linspace(0, 0.9, len(speeds)))
        for speed, color in zip(speeds, colors, strict=True):
            row = [p for p in angle_points if p.forward_speed_m_per_s == speed]
            angles = _column(row, "touchdown_angle_deg")
            ax.plot(angles, _column(row, "k_time") / 1e3, "-", color=color, label=f"K_time, u={speed:g}")
            ax.plot(angles, _column(row, "k_tmm") / 1e3, "--", color=color, label=f"TMM, u={speed:g}")
        ax.set_yscale("log")
        ax.set_xlabel("touchdown angle theta0 (deg)")
        ax.set_ylabel("leg stiffness (kN/m)")
        ax.set_title("Fig. 5c: stiffness vs touchdown angle")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7, ncol=2)
        paths.append(_save(fig, out_dir / "fig5c_stiffness_vs_angle.png"))

    vertical_points = _select(points, "vertical")
    if vertical_points:
        fig = Figure(figsize=(7, 4.5))
        ax = fig.subplots()
        _stiffness_vs(ax, vertical_points, "vertical_speed_m_per_s", "touchdown vertical speed vy0 (m/s)",
                      f"Fig. 5d: u = {vertical_points[0].forward_speed_m_per_s:g} m/s")
        paths.append(_save(fig, out_dir / "fig5d_stiffness_vs_vertical_speed.png"))
    return paths


def plot_figure6(points: Sequence[StudyPoint], out_dir: Path) -> list[Path]:
    """Newton iterations from TMM vs HMM (6a) and the stance-time error of each estimate (6b)."""
    selected = _select(points, "speed", "strategy")
    if not selected:
        return []
    speed = _column(selected, "forward_speed_m_per_s")
    fig = Figure(figsize=(12, 4.5))
    ax_iter, ax_err = fig.subplots(1, 2)
    width = 0.2
    bars = (
        ("iterations_time_from_tmm", "K_time from TMM", "tab:red", -1.5),
        ("iterations_time_from_hmm", "K_time from HMM", "tab:green", -0.5),
        ("iterations_sym_from_tmm", "K_sym from TMM", "salmon", 0.5),
        ("iterations_sym_from_hmm", "K_sym from HMM", "lightgreen", 1.5),
    )
    for name, label, color, offset in bars:
        ax_iter.bar(speed + offset * width, _column(selected, name), width, color=color, label=label)
    ax_iter.set_xlabel("forward speed u (m/s)")
    ax_iter.set_ylabel("Newton updates (-1: failed)")
    ax_iter.set_title("Fig. 6a: iterations by initial value")
    ax_iter.legend(fontsize=7)
    ax_iter.grid(True, axis="y", alpha=0.3)
    for name, label, color in (
        ("stance_time_error_tmm", "TMM", "tab:red"),
        ("stance_time_error_tmm_implicit", "TMM-implicit", "tab:orange"),
        ("stance_time_error_hmm", "HMM", "tab:green"),
    ):
        ax_err.plot(speed, 100 * _column(selected, name), marker=".", color=color, label=label)
    ax_err.axhline(0.0, color="k", lw=0.8)
    ax_err.set_xlabel("forward speed u (m/s)")
    ax_err.set_ylabel("stance time error (Ts - Ts0) / Ts0 (%)")
    ax_err.set_title("Fig. 6b: stance-time error of each estimate (exact stance)")
    ax_err.legend(fontsize=7)
    ax_err.grid(True, alpha=0.3)
    return [_save(fig, out_dir / "fig6_iterations_and_stance_time_error.png")]


def _save(fig, path: Path) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    return path
