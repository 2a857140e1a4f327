"""The training curve reads back exactly the scalars a TensorBoard writer logged, and plots them."""

from pathlib import Path

import pytest
from torch.utils.tensorboard import SummaryWriter

from agents.training_curve import plot_training_curve, read_scalars


def _log(tmp_path: Path) -> Path:
    log_dir = tmp_path / "tensorboard" / "ppo_residual_1"
    writer = SummaryWriter(log_dir=str(log_dir))
    for step, value in [(512, 10.0), (1024, 12.5), (1536, 11.0)]:
        writer.add_scalar("rollout/ep_rew_mean", value, step)
    writer.add_scalar("eval/mean_reward", 160.25, 1000)
    writer.add_scalar("train/loss", 3.0, 512)  # not plotted
    writer.close()
    return tmp_path / "tensorboard"


def test_read_scalars_returns_what_was_logged(tmp_path: Path) -> None:
    series = read_scalars(_log(tmp_path))
    assert series == {
        "rollout/ep_rew_mean": [(512, 10.0), (1024, 12.5), (1536, 11.0)],
        "eval/mean_reward": [(1000, 160.25)],
    }


def test_plot_training_curve_writes_a_png(tmp_path: Path) -> None:
    out = plot_training_curve(_log(tmp_path), tmp_path / "curve.png")
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_a_folder_without_logs_is_a_named_error(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match="log_dir .* holds no TensorBoard event file"):
        read_scalars(tmp_path)
