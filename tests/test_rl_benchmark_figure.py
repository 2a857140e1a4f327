"""``slip-bench rl-benchmark``'s learning-curve figure from small seeded curves: each learner's plotted line and
band are its numbers against hops, the PNG is written whole, and the docs draw the same figure from the part of
the summary they keep."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from matplotlib.collections import PolyCollection
from matplotlib.colors import to_rgb
from matplotlib.figure import Figure
from matplotlib.image import imread

from evaluation.rl_benchmark.plots import learning_curve_data, plot_learning_curves

HOPS = [256, 512, 768, 1024]


def _summary(seed: int) -> dict:
    """A benchmark summary's shape with random curves (band around the IQM) and the fields the figure ignores."""
    rng = np.random.default_rng(seed)
    learners: dict = {}
    for name, runs in (("ppo-residual", 5), ("ppo-scratch", 3)):
        iqm = np.sort(rng.uniform(0.05, 0.5, len(HOPS)))[::-1]
        low, high = iqm * rng.uniform(0.6, 0.95, len(HOPS)), iqm * rng.uniform(1.05, 1.6, len(HOPS))
        learners[name] = {"runs": runs, "seeds": list(range(runs)), "profiles": {"paper": {}},
                          "learning_curve": {"timesteps": HOPS, "iqm": iqm.tolist(), "ci_low": low.tolist(),
                                             "ci_high": high.tolist()}}
    learners["sac-residual"] = {"runs": 0}  # every run failed: no curve
    return {"learners": learners, "tmm": {"validation_speed_rmse_m_per_s": float(rng.uniform(0.1, 0.3)),
                                          "test_speed_rmse_m_per_s": {"paper": [0.2]}}}


def _plotted(fig: Figure) -> dict[str, tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """Each labelled line's (x, y) and the vertices of the band drawn in its colour (none for TMM's)."""
    (ax,) = fig.axes
    bands = [c for c in ax.collections if isinstance(c, PolyCollection)]
    out = {}
    for line in ax.get_lines():
        same_colour = [b for b in bands if np.allclose(b.get_facecolor()[0][:3], to_rgb(line.get_color()))]
        vertices = same_colour[0].get_paths()[0].vertices if same_colour else np.empty((0, 2))
        out[line.get_label()] = (np.asarray(line.get_xdata(), float), np.asarray(line.get_ydata(), float), vertices)
    return out


def test_each_learner_s_line_and_band_are_its_iqm_and_interval_against_hops(tmp_path: Path) -> None:
    summary = _summary(seed=3)
    png = tmp_path / "learning_curves.png"
    plotted = _plotted(plot_learning_curves(summary, png))
    assert sorted(plotted) == ["TMM", "ppo-residual (IQM, 5 runs)", "ppo-scratch (IQM, 3 runs)"]
    for name in ("ppo-residual", "ppo-scratch"):
        curve = summary["learners"][name]["learning_curve"]
        x, y, band = plotted[f"{name} (IQM, {summary['learners'][name]['runs']} runs)"]
        assert x.tolist() == HOPS and y.tolist() == curve["iqm"]
        corners = {(float(a), float(b)) for a, b in band}
        for hops, low, high in zip(HOPS, curve["ci_low"], curve["ci_high"], strict=True):
            assert (hops, low) in corners and (hops, high) in corners
        assert band[:, 1].min() == min(curve["ci_low"]) and band[:, 1].max() == max(curve["ci_high"])
    assert set(plotted["TMM"][1]) == {summary["tmm"]["validation_speed_rmse_m_per_s"]}
    assert sorted(p.name for p in tmp_path.iterdir()) == ["learning_curves.png"]  # no partial file left
    assert imread(png).shape[:2] == (440, 770)  # 7 x 4 in at 110 dpi


def test_the_docs_part_of_the_summary_draws_the_same_figure(tmp_path: Path) -> None:
    summary = _summary(seed=4)
    kept = learning_curve_data(summary)
    assert sorted(kept["learners"]) == ["ppo-residual", "ppo-scratch"]
    assert "seeds" not in kept["learners"]["ppo-residual"] and "test_speed_rmse_m_per_s" not in kept["tmm"]
    plot_learning_curves(summary, tmp_path / "full.png")
    plot_learning_curves(kept, tmp_path / "kept.png")
    assert (tmp_path / "full.png").read_bytes() == (tmp_path / "kept.png").read_bytes()


def test_a_failed_write_leaves_the_previous_png_as_it_was(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    png = tmp_path / "learning_curves.png"
    plot_learning_curves(_summary(seed=5), png)
    before = png.read_bytes()

    def half_written(self: Figure, path: Path, **kwargs: object) -> None:
        Path(path).write_bytes(b"\x89PNG half")
        raise OSError("disk full")

    monkeypatch.setattr(Figure, "savefig", half_written)
    with pytest.raises(OSError, match="disk full"):
        plot_learning_curves(_summary(seed=6), png)
    assert png.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["learning_curves.png"]
