"""The training curve of a PPO run, read from its TensorBoard logs into one PNG.

Why: a shipped model carries the evidence of how it was trained (``agents/pretrained/``), and a
PNG is readable where TensorBoard is not running.
"""

from __future__ import annotations

from pathlib import Path

#: The scalars plotted, each in its own panel: SB3's rollout return and evaluation return.
CURVE_TAGS = ("rollout/ep_rew_mean", "eval/mean_reward")


def read_scalars(log_dir: str | Path, tags: tuple[str, ...] = CURVE_TAGS) -> dict[str, list[tuple[int, float]]]:
    """``{tag: [(timestep, value), ...]}`` of every TensorBoard event file under ``log_dir``.

    Raises ``ValueError`` naming ``log_dir`` if it holds no event file.
    """
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    log_dir = Path(log_dir)
    event_files = sorted(log_dir.rglob("events.out.tfevents.*"))
    if not event_files:
        raise ValueError(f"log_dir {log_dir} holds no TensorBoard event file (events.out.tfevents.*)")
    series: dict[str, list[tuple[int, float]]] = {tag: [] for tag in tags}
    for path in event_files:
        accumulator = EventAccumulator(str(path))
        accumulator.Reload()
        available = set(accumulator.Tags()["scalars"])
        for tag in tags:
            if tag in available:
                series[tag].extend((event.step, float(event.value)) for event in accumulator.Scalars(tag))
    return {tag: sorted(points) for tag, points in series.items()}


def plot_training_curve(log_dir: str | Path, out_png: str | Path, title: str = "PPO residual") -> Path:
    """Write ``out_png``: one panel per :data:`CURVE_TAGS` scalar against timesteps (hops)."""
    from matplotlib.figure import Figure

    series = read_scalars(log_dir)
    figure = Figure(figsize=(8, 3.2), layout="constrained")
    axes = figure.subplots(1, len(series))
    for ax, (tag, points) in zip(axes, series.items(), strict=True):
        if points:
            steps, values = zip(*points, strict=True)
            ax.plot(steps, values, marker="o" if len(points) < 30 else None, markersize=3)
        ax.set_title(tag)
        ax.set_xlabel("timesteps (hops)")
        ax.grid(alpha=0.3)
    figure.suptitle(title)
    out_png = Path(out_png)
    figure.savefig(out_png, dpi=110)
    return out_png
