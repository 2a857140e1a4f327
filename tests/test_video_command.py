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
