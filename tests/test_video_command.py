"""``slip-bench video``: its ``SECTION.KEY=VALUE`` overrides reach the env; a bad one fails by name.

No frame is rendered here but in the one small run: the checks run before any frame.
"""

from pathlib import Path

import pytest

from evaluation.video import env_overrides, make_video_env
from slip_bench.cli import main


def test_an_override_reaches_the_env() -> None:
    kwargs = env_overrides(["disturbances.terrain_step_std_m=0.02", "env.render_fps=12"])
    env = make_video_env(48, 32, kwargs)
    try:
        config = env.unwrapped.config
        assert config.disturbances.terrain_step_std_m == 0.02
        assert env.unwrapped.metadata["render_fps"] == 12
        assert (config.env.render_width, config.env.render_height) == (48, 32)
    finally:
        env.close()


@pytest.mark.parametrize(("override", "named"), [
    ("disturbances.terrain_step_std=0.02", "terrain_step_std"),  # unknown key
    ("scenery.colour=1", "scenery"),  # unknown section
    ("disturbances.terrain_step_std_m=-1", "terrain_step_std_m"),  # out of range
    ("env.render_width=100", "--width"),  # the option owns it
])
def test_a_bad_override_is_a_value_error_naming_it(override: str, named: str) -> None:
    with pytest.raises(ValueError, match=named):
        env_overrides([override])


def test_an_unknown_profile_is_exit_code_2_naming_it(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["video", "--out", str(tmp_path / "v.gif"), "--profile", "sprint"]) == 2
    assert "'sprint'" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


def test_a_bad_override_is_exit_code_2_before_any_file(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    argv = ["video", "--out", str(tmp_path / "v.gif"), "disturbances.terrain_step_std=0.02"]
    assert main(argv) == 2
    assert "terrain_step_std" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


@pytest.mark.slow
def test_video_with_overrides_writes_a_gif(tmp_path: Path) -> None:
    out = tmp_path / "rough.gif"
    argv = ["video", "--policy", "tmm", "--hops", "2", "--out", str(out), "--width", "64", "--height", "48",
            "disturbances.terrain_step_std_m=0.02", "env.render_fps=10"]
    assert main(argv) == 0
    assert out.stat().st_size > 0


def test_the_caption_names_hop_speeds_stiffness_and_angle() -> None:
    import math

    from evaluation.video import caption_text

    info = {"hop": 3, "target_speed": 2.0, "stiffness": 10400.0, "commanded_touchdown_angle": math.radians(18.5),
            "ground_height_m": 0.012}
    text = caption_text(info, 1.94)
    for part in ("hop 3", "speed 1.94 m/s", "target 2.00 m/s", "stiffness 10.4 kN/m", "touchdown 18.5 deg",
                 "ground +1.2 cm"):
        assert part in text
    assert "ground" not in caption_text({**info, "ground_height_m": 0.0}, 1.94)


def test_the_caption_is_burnt_into_a_band_at_the_top_only() -> None:
    import numpy as np

    from evaluation.video import burn_caption

    frames = [np.full((120, 160, 3), 128, dtype=np.uint8) for _ in range(2)]
    out = burn_caption(frames, "hop 0   speed 1.00 m/s\nstiffness 10.0 kN/m")
    assert len(out) == 2 and out[0].shape == frames[0].shape and out[0].dtype == np.uint8
    changed = np.any(out[0] != frames[0], axis=(1, 2))
    band = int(np.argmin(changed))  # the first row left as it was
    assert 0 < band < 60 and not changed[band:].any()  # a band at the top, the rest untouched
    assert out[0][:band].max() > 200 > 128 * 0.45 + 1  # white text on the darkened band
    assert np.array_equal(frames[0], np.full((120, 160, 3), 128))  # the input is not written
    assert burn_caption([], "x") == []
