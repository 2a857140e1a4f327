"""The render modes, and whether ``render_mode="human"`` can open a window here, decided before any GLFW call.

Why: on a machine without a display GLFW does not fail with an exception, it aborts the whole Python
process (SIGABRT), which is what ``gymnasium.utils.env_checker.check_env`` with its default render check
does to a headless user; asking the environment variables first turns that into a one-line error.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Mapping

#: The render modes the env takes (``render_mode`` is one of these or None).
RENDER_MODES = ("human", "rgb_array", "rgb_array_list")
#: The modes that draw during a hop (``rgb_array`` renders only when ``render()`` is called): a hop run for
#: another purpose (an oracle's candidates) would be drawn too.
IN_HOP_RENDER_MODES = ("human", "rgb_array_list")

#: ``MUJOCO_GL`` values that select an off-screen OpenGL back-end (no window can be opened with them).
OFFSCREEN_GL_BACKENDS = ("egl", "osmesa")
#: The variables through which a Linux (or other X11/Wayland) desktop tells programs where its display is.
DISPLAY_VARIABLES = ("DISPLAY", "WAYLAND_DISPLAY")
#: Platforms whose windows do not go through X11 or Wayland, so an unset ``DISPLAY`` says nothing there.
NATIVE_WINDOW_PLATFORMS = ("darwin", "win32", "cygwin")


class HumanRenderUnavailableError(ValueError):
    """``render_mode="human"`` was asked for where no window can be opened; the message names the cause."""


def headless_reason(environ: Mapping[str, str], platform: str) -> str | None:
    """Why a GLFW window cannot be opened with these environment variables on ``platform`` (``sys.platform``
    values), or None if nothing says it cannot.

    Checked, in order: ``MUJOCO_GL`` set to an off-screen back-end (any platform), then, outside macOS and
    Windows, neither ``DISPLAY`` nor ``WAYLAND_DISPLAY`` set (an empty value counts as unset).
    """
    backend = environ.get("MUJOCO_GL", "").strip().lower()
    if backend in OFFSCREEN_GL_BACKENDS:
        return f"MUJOCO_GL={backend} selects off-screen rendering, which cannot open a window"
    if not platform.startswith(NATIVE_WINDOW_PLATFORMS) and not any(environ.get(v) for v in DISPLAY_VARIABLES):
        return "no display: neither DISPLAY nor WAYLAND_DISPLAY is set"
    return None


def require_window_for_human_render(render_mode: str | None) -> None:
    """Raise :class:`HumanRenderUnavailableError` if ``render_mode`` is ``"human"`` and :func:`headless_reason`
    finds a cause in this process's environment; any other mode needs no window and passes."""
    if render_mode != "human":
        return
    reason = headless_reason(os.environ, sys.platform)
    if reason is not None:
        raise HumanRenderUnavailableError(
            f'render_mode="human" needs a window, but {reason}; use render_mode="rgb_array" '
            '(or "rgb_array_list") with MUJOCO_GL=egl for off-screen frames'
        )
