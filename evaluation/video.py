"""``slip-bench video``: run a policy on ``SlipHopper-v0`` and save the run as a GIF (or MP4).

Frames are the env's ``rgb_array_list`` frames (every hop's motion at ``render_fps`` of simulated
time, on one clock across hops), written at ``render_fps``, so the video plays in real time.
Policies: ``constant`` (the neutral-point angle and the HMM stiffness for the target speed, fixed),
``random`` (uniform actions), or any name
:func:`baselines.registry.make_policy` knows (the analytic baselines and ``ppo-residual``).
The file is written whole or not at all. ``SECTION.KEY=VALUE`` overrides (the env's sections, as
``slip-bench evaluate`` takes them) go to ``gym.make``, so a video shows the run a study measured, e.g.
``disturbances.terrain_step_std_m=0.02`` for rough ground.
"""

from __future__ import annotations

import argparse
import math
import os
from pathlib import Path
from typing import Any

import numpy as np

from slip_common.config import (
    ConfigError,
    add_override_argument,
    check_override_sections,
    parse_overrides,
)
from slip_model.strategy import start_pose

os.environ.setdefault("MUJOCO_GL", "egl")

#: The env's config sections (:class:`slip_env.config.SlipHopperConfig`): every override of the command line
#: is one of theirs and goes to ``gym.make``.
ENV_SECTIONS = ("hopper", "controller", "env", "disturbances", "strategy")
#: Overrides the options own: the frame size is ``--width`` x ``--height``, one place each.
OWNED_BY_OPTIONS = {"env.render_width": "--width", "env.render_height": "--height"}


class _ConstantPolicy:
    """The action a Raibert hopper would start with at ``target_speed``, held every hop."""

    def __init__(self, env: Any, target_speed: float) -> None:
        cfg = env.unwrapped.config
        angle, stiffness = start_pose(target_speed, cfg.hopper.mass_kg, cfg.hopper.leg_rest_length_m, cfg.strategy)
        self.action = np.array([stiffness, angle], dtype=np.float32)

    def predict(self, observation: np.ndarray, deterministic: bool = True) -> tuple[np.ndarray, None]:
        return self.action.copy(), None


class _RandomPolicy:
    def __init__(self, env: Any, seed: int) -> None:
        self.space = env.action_space
        self.space.seed(seed)

    def predict(self, observation: np.ndarray, deterministic: bool = True) -> tuple[np.ndarray, None]:
        return self.space.sample(), None


def make_video_policy(name: str, env: Any, target_speed: float, seed: int) -> Any:
    """``constant``, ``random``, or a named policy of :mod:`baselines.registry`."""
    if name == "constant":
        return _ConstantPolicy(env, target_speed)
    if name == "random":
        return _RandomPolicy(env, seed)
    from baselines.registry import make_policy

    return make_policy(name, env)


def configure_parser(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--policy", default="constant", help="constant, random, or a policy name (tmm, hmm, ...)")
    parser.add_argument("--hops", type=int, default=20, help="number of hops to record")
    parser.add_argument("--target-speed", type=float, default=2.0, help="constant target speed, m/s")
    parser.add_argument("--profile", default=None, help="a speed profile name instead of --target-speed "
                        "(paper, ultra, braking, low, validation, ...)")
    parser.add_argument("--no-caption", action="store_true", help="no hop/speed/stiffness caption on the frames")
    parser.add_argument("--out", type=Path, default=Path("run.gif"), help="output file (.gif or .mp4)")
    parser.add_argument("--force", action="store_true", help="replace an existing --out file")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--width", type=int, default=480)
    parser.add_argument("--height", type=int, default=360)
    add_override_argument(parser, ENV_SECTIONS)


def env_overrides(texts: list[str]) -> dict[str, Any]:
    """The command line's ``SECTION.KEY=VALUE`` overrides as ``gym.make`` keywords, each checked against
    the env's config (a ConfigError names the bad one) before any frame is rendered."""
    from slip_env.config import load_hopper_config

    overrides = parse_overrides(texts)
    check_override_sections(overrides, ENV_SECTIONS)
    for key, option in OWNED_BY_OPTIONS.items():
        if key in overrides:
            raise ConfigError(f"override {key} is set by {option}; pass {option} instead")
    load_hopper_config(None, overrides)
    return overrides


def make_video_env(width: int, height: int, env_kwargs: dict[str, Any] | None = None) -> Any:
    """``SlipHopper-v0`` recording ``rgb_array_list`` frames of ``width`` x ``height`` pixels, built with
    the overrides ``env_kwargs`` (``{"disturbances.terrain_step_std_m": 0.02}``)."""
    import gymnasium as gym

    import slip_env  # noqa: F401  (registers SlipHopper-v0)

    return gym.make(
        "SlipHopper-v0",
        render_mode="rgb_array_list",
        render_width=width,
        render_height=height,
        **dict(env_kwargs or {}),
    )


def caption_text(info: dict[str, Any], start_speed_m_per_s: float) -> str:
    """The caption of one hop's frames: hop, forward speed at the apex it starts from, target speed, the
    commanded stiffness (kN/m) and touchdown angle (deg), and the floor it lands on when not the nominal one."""
    text = (
        f"hop {int(info['hop'])}   speed {start_speed_m_per_s:.2f} m/s   target {float(info['target_speed']):.2f} m/s\n"
        f"stiffness {float(info['stiffness']) / 1000.0:.1f} kN/m   "
        f"touchdown {math.degrees(float(info['commanded_touchdown_angle'])):.1f} deg"
    )
    ground_m = float(info.get("ground_height_m", 0.0))
    if ground_m != 0.0:
        text += f"   ground {100.0 * ground_m:+.1f} cm"
    return text


def burn_caption(frames: list[np.ndarray], text: str) -> list[np.ndarray]:
    """``frames`` (H x W x 3 uint8, one size) with ``text`` written in white on a dark band at the top.

    Why a band drawn once per hop and blended into each frame with numpy: the frames of a hop share
    their caption, and PIL per frame would cost more than the rendering.
    """
    if not frames:
        return []
    from PIL import Image, ImageDraw, ImageFont

    height, width = frames[0].shape[:2]
    size = max(8, round(width / 34))
    font = ImageFont.load_default(size=size)
    lines = text.count("\n") + 1
    band_h = min(height, lines * round(size * 1.25) + size // 2)
    band = Image.new("L", (width, band_h), 0)
    ImageDraw.Draw(band).multiline_text((size // 2, size // 4), text, fill=255, font=font, spacing=size // 4)
    ink = np.asarray(band, dtype=np.float32)[..., None] / 255.0
    out = []
    for frame in frames:
        framed = frame.copy()
        top = framed[:band_h].astype(np.float32) * 0.45  # darkened, so white text reads on sky or body
        framed[:band_h] = (top * (1.0 - ink) + 255.0 * ink).astype(np.uint8)
        out.append(framed)
    return out


def record(
    policy_name: str,
    hops: int,
    target_speed: float,
    seed: int,
    width: int,
    height: int,
    env_kwargs: dict[str, Any] | None = None,
    profile: str | None = None,
    caption: bool = True,
) -> tuple[list[np.ndarray], int]:
    """Frames of ``hops`` hops of ``policy_name`` and their rate (frames per simulated second); a
    terminated episode is reset and continued. ``env_kwargs``: more ``gym.make`` keywords (overrides);
    ``profile``: a speed profile name (:data:`slip_env.profiles.PROFILES`) instead of ``target_speed``;
    ``caption``: each hop's frames carry :func:`caption_text`."""
    from slip_env.profiles import make_profile

    env = make_video_env(width, height, env_kwargs)

    def options() -> dict[str, Any]:
        return {"speed_profile": make_profile(profile)} if profile else {"target_speed": target_speed}

    try:
        obs, reset_info = env.reset(seed=seed, options=options())
        policy = make_video_policy(policy_name, env, float(reset_info["target_speed"]), seed)
        start_speed = float(reset_info["initial_speed"])
        frames: list[np.ndarray] = []
        for _ in range(hops):
            action, _ = policy.predict(obs, deterministic=True)
            obs, _, terminated, truncated, info = env.step(action)
            hop_frames = env.render()  # the reset's apex frame (first time) and this hop's motion
            frames.extend(burn_caption(hop_frames, caption_text(info, start_speed)) if caption else hop_frames)
            start_speed = float(info["forward_speed"])
            if terminated or truncated:
                obs, reset_info = env.reset(options=options())
                start_speed = float(reset_info["initial_speed"])
                if hasattr(policy, "reset"):
                    policy.reset()
        return frames, int(env.metadata["render_fps"])
    finally:
        env.close()


def check_args(args: argparse.Namespace) -> None:
    """Every option in range, before any frame is rendered; a ConfigError names the option and the range."""
    from slip_env.profiles import MAX_SPEED_M_PER_S

    if not 1 <= args.hops <= 100_000:
        raise ConfigError(f"--hops must be an integer in [1, 100000], got {args.hops}")
    if not (math.isfinite(args.target_speed) and 0 <= args.target_speed <= MAX_SPEED_M_PER_S):
        raise ConfigError(f"--target-speed must be in [0, {MAX_SPEED_M_PER_S:g}] m/s, got {args.target_speed}")
    if args.seed < 0:
        raise ConfigError(f"--seed must be >= 0, got {args.seed}")
    if not 16 <= args.width <= 1280 or not 16 <= args.height <= 960:
        raise ConfigError(f"--width must be in [16, 1280] and --height in [16, 960], got {args.width} x {args.height}")
    if args.out.suffix.lower() not in (".gif", ".mp4"):
        raise ConfigError(f"--out must end in .gif or .mp4, got {args.out}")
    if args.out.is_dir():
        raise ConfigError(f"--out {args.out} is a folder; give a .gif or .mp4 file name")
    if (args.out.exists() or args.out.is_symlink()) and not getattr(args, "force", False):
        raise ConfigError(f"--out {args.out} exists; refusing to replace it (pass --force to replace it)")
    env_overrides(getattr(args, "overrides", []))
    if getattr(args, "profile", None) is not None:
        from slip_env.profiles import make_profile

        make_profile(args.profile)  # a ValueError naming an unknown profile, before any frame


def run(args: argparse.Namespace) -> int:
    import imageio.v2 as imageio

    from slip_common.atomic_io import atomic_file

    check_args(args)
    suffix = args.out.suffix.lower()
    frames, fps = record(
        args.policy, args.hops, args.target_speed, args.seed, args.width, args.height,
        env_overrides(getattr(args, "overrides", [])), profile=getattr(args, "profile", None),
        caption=not getattr(args, "no_caption", False),
    )
    with atomic_file(args.out) as partial:
        if suffix == ".gif":
            imageio.mimsave(partial, frames, duration=1000.0 / fps, loop=0)
        else:
            imageio.mimsave(partial, frames, fps=fps)
    print(f"wrote {len(frames)} frames ({args.hops} hops of policy {args.policy!r}) to {args.out}")
    return 0
