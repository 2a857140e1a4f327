"""Wrappers for ``SlipHopper-v0`` that Gymnasium does not quite provide.

:class:`RecordHopVideo` is Gymnasium's ``RecordVideo`` for an env whose step is a whole hop. Why it
exists: with ``render_mode="rgb_array_list"`` the env's ``render()`` returns the frames of the hop
just made, at ``render_fps`` of simulated time, but Gymnasium's ``RecordVideo`` (1.x) keeps only the
last frame of each step's list, so its video shows one frame per hop. This subclass keeps them all
and is otherwise ``RecordVideo`` (triggers, ``video_length``, file names, fps from ``render_fps``).
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
from gymnasium.wrappers import RecordVideo


class RecordHopVideo(RecordVideo):
    """``RecordVideo`` that records every frame of an ``rgb_array_list`` env (one hop's motion per step).

    ``env`` must have ``render_mode="rgb_array_list"`` (else ``ValueError``); the other arguments are
    ``gymnasium.wrappers.RecordVideo``'s (it needs ``moviepy``). A video of an episode of ``S``
    simulated seconds has ``1 + floor(S * render_fps)`` frames and plays in real time.
    """

    def __init__(self, env: gym.Env, video_folder: str, **kwargs: Any) -> None:
        if env.render_mode != "rgb_array_list":
            raise ValueError(
                f"env render_mode must be 'rgb_array_list' for RecordHopVideo, got {env.render_mode!r}; "
                "use gymnasium.wrappers.RecordVideo for one frame per step"
            )
        super().__init__(env, video_folder, **kwargs)

    def _capture_frame(self) -> None:
        # Overrides RecordVideo's hook (Gymnasium 1.x), which keeps only frames[-1] of a list render.
        assert self.recording, "Cannot capture a frame, recording wasn't started."
        frames = self.env.render()
        if not isinstance(frames, list):
            raise TypeError(f"rgb_array_list render() must return a list of frames, got {type(frames).__name__}")
        self.recorded_frames.extend(frames)
