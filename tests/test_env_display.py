"""``render_mode="human"`` on a machine without a window: a named one-line error from the constructor,
where GLFW would abort the whole process. The environment variables are set per test, so the
outcome does not depend on the machine the tests run on."""

from __future__ import annotations

import sys

import gymnasium as gym
import pytest

import slip_env  # noqa: F401  (registers the env ids)
from slip_env.display import HumanRenderUnavailableError, headless_reason
from slip_env.hopper import SlipHopperEnv

OFFSCREEN_CAUSE = "selects off-screen rendering, which cannot open a window"


@pytest.fixture
def linux_without_display(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(sys, "platform", "linux")
    for variable in ("DISPLAY", "WAYLAND_DISPLAY", "MUJOCO_GL"):
        monkeypatch.delenv(variable, raising=False)


@pytest.mark.parametrize("env_id", ["SlipHopper-v0", "SlipHopperResidual-v0"])
def test_human_mode_without_a_display_is_a_named_error(linux_without_display: None, env_id: str) -> None:
    with pytest.raises(HumanRenderUnavailableError) as caught:
        gym.make(env_id, render_mode="human")
    message = str(caught.value)
    assert isinstance(caught.value, ValueError)
    assert "\n" not in message
    assert message.startswith('render_mode="human" needs a window')
    assert "neither DISPLAY nor WAYLAND_DISPLAY is set" in message
    assert 'use render_mode="rgb_array"' in message


@pytest.mark.parametrize("backend", ["egl", "osmesa", "EGL"])
def test_human_mode_with_an_offscreen_gl_backend_is_a_named_error_even_with_a_display(
    monkeypatch: pytest.MonkeyPatch, backend: str
) -> None:
    monkeypatch.setenv("DISPLAY", ":0")
    monkeypatch.setenv("MUJOCO_GL", backend)
    expected = rf'^render_mode="human" needs a window, but MUJOCO_GL={backend.lower()} selects off-screen rendering'
    with pytest.raises(HumanRenderUnavailableError, match=expected):
        SlipHopperEnv(render_mode="human")


@pytest.mark.parametrize("render_mode", [None, "rgb_array", "rgb_array_list"])
def test_offscreen_modes_need_no_display(linux_without_display: None, render_mode: str | None) -> None:
    env = gym.make("SlipHopper-v0", render_mode=render_mode, max_hops=1)
    assert env.unwrapped.render_mode == render_mode
    env.close()


def test_human_mode_with_a_display_is_constructed(monkeypatch: pytest.MonkeyPatch) -> None:
    # The constructor opens no window (the renderer is lazy), so this runs headless too.
    monkeypatch.setenv("DISPLAY", ":0")
    monkeypatch.setenv("MUJOCO_GL", "glfw")
    assert SlipHopperEnv(render_mode="human").render_mode == "human"


@pytest.mark.parametrize(
    ("environ", "platform", "expected"),
    [
        ({}, "linux", "no display: neither DISPLAY nor WAYLAND_DISPLAY is set"),
        ({"DISPLAY": ""}, "linux", "no display: neither DISPLAY nor WAYLAND_DISPLAY is set"),
        ({"DISPLAY": ":1"}, "linux", None),
        ({"WAYLAND_DISPLAY": "wayland-0"}, "linux", None),
        ({}, "freebsd14", "no display: neither DISPLAY nor WAYLAND_DISPLAY is set"),
        ({}, "darwin", None),  # macOS and Windows open windows without X11 or Wayland
        ({}, "win32", None),
        ({"MUJOCO_GL": "osmesa"}, "darwin", f"MUJOCO_GL=osmesa {OFFSCREEN_CAUSE}"),
        ({"MUJOCO_GL": "glfw", "DISPLAY": ":0"}, "linux", None),
    ],
)
def test_headless_reason(environ: dict[str, str], platform: str, expected: str | None) -> None:
    assert headless_reason(environ, platform) == expected
