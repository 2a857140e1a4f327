"""Rendering in ``rgb_array_list`` mode: every hop's motion at render_fps, on one clock, into videos.

Small frames and a low ``render_fps`` keep the off-screen (EGL) rendering cheap.
"""

import math
import warnings

import gymnasium as gym
import imageio.v2 as imageio
import numpy as np
import pytest
from gymnasium.utils.passive_env_checker import env_render_passive_checker
from gymnasium.wrappers import RecordVideo

import slip_env  # noqa: F401  (registers the envs)
from baselines.registry import make_policy
from slip_env.hopper import SlipHopperEnv
from slip_env.rendering import CAMERA_HEIGHT_M
from slip_env.wrappers import RecordHopVideo

pytestmark = pytest.mark.slow  # physics runs: the full tier (.ci/run), not the edit loop

ACTION = np.array([7402.0, 0.34], dtype=np.float32)
SMALL = {"render_width": 48, "render_height": 32, "render_fps": 10}


def _frames_expected(simulated_s: float, fps: int) -> int:
    return 1 + math.floor(simulated_s * fps)


def test_rgb_array_list_returns_each_hops_frames_at_render_fps_and_leaves_physics_alone() -> None:
    rendered = SlipHopperEnv(render_mode="rgb_array_list", **SMALL)
    plain = SlipHopperEnv(**SMALL)
    policy = make_policy("tmm", plain)
    obs_r, _ = rendered.reset(seed=3, options={"target_speed": 2.0})
    obs_p, _ = plain.reset(seed=3, options={"target_speed": 2.0})
    first = rendered.render()
    assert len(first) == 1 and first[0].shape == (32, 48, 3)  # the reset's apex
    assert rendered.render() == []  # render() hands the frames over once
    total, start = 1, 0.0
    for _ in range(3):
        action, _ = policy.predict(obs_p)
        obs_r, _, terminated, _, info_r = rendered.step(action)
        obs_p, _, _, _, info_p = plain.step(action)
        assert not terminated
        np.testing.assert_array_equal(obs_r, obs_p)  # rendering never changes the simulation
        assert info_r["time"] == info_p["time"]
        frames = rendered.render()
        hop_s = info_r["time"] - start
        start = info_r["time"]
        # One hop of ~0.5 s at 10 fps: its frames are the clock's ticks inside the hop.
        assert abs(len(frames) - hop_s * SMALL["render_fps"]) <= 1
        assert all(f.shape == (32, 48, 3) and f.dtype == np.uint8 for f in frames)
        total += len(frames)
    # One clock across hops: 1 + floor(simulated time * fps) frames in all, to within one physics step.
    assert abs(total - _frames_expected(info_r["time"], SMALL["render_fps"])) <= 1
    # Frames accumulate until render() is called; reset forgets them.
    for _ in range(2):
        obs_r, *_, info = rendered.step(policy.predict(obs_r)[0])
    assert abs(len(rendered.render()) - (info["time"] - start) * SMALL["render_fps"]) <= 1
    rendered.step(ACTION)
    rendered.reset(seed=0)
    assert len(rendered.render()) == 1
    rendered.close()


@pytest.mark.parametrize("mode", ["rgb_array", "rgb_array_list"])
def test_gymnasium_passive_render_checker(mode: str) -> None:
    env = gym.make("SlipHopper-v0", render_mode=mode, **SMALL)
    assert not isinstance(env, gym.wrappers.RenderCollection)  # the env renders lists itself
    env.reset(seed=0)
    # The checker only warns: collect its warnings and require none (a render() of None or of a wrong
    # frame type earns one).
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        env_render_passive_checker(env.unwrapped)
    assert [str(w.message) for w in caught] == []
    env.close()


def _record(wrapper, folder, max_hops: int) -> tuple[float, int, int]:
    """Record one episode of ``max_hops`` hops: (simulated time, hops made, frames in the video)."""
    env = wrapper(
        gym.make("SlipHopper-v0", render_mode="rgb_array_list", max_hops=max_hops, **SMALL),
        str(folder),
        episode_trigger=lambda episode: True,
    )
    env.reset(seed=0, options={"target_speed": 2.0})
    hops = 0
    while True:
        *_, terminated, truncated, info = env.step(ACTION)
        hops += 1
        if terminated or truncated:
            break
    env.close()  # writes the video
    (video,) = sorted(folder.glob("*.mp4"))
    reader = imageio.get_reader(video)
    try:
        assert reader.get_meta_data()["fps"] == SMALL["render_fps"]
        return info["time"], hops, reader.count_frames()
    finally:
        reader.close()


def test_record_hop_video_writes_real_motion(tmp_path) -> None:
    simulated_s, hops, frames = _record(RecordHopVideo, tmp_path / "hop", max_hops=3)
    assert hops == 3 and simulated_s > 1.0
    assert abs(frames - _frames_expected(simulated_s, SMALL["render_fps"])) <= 1


def test_gymnasium_record_video_keeps_one_frame_per_hop(tmp_path) -> None:
    # Why RecordHopVideo exists: Gymnasium 1.x's RecordVideo keeps the last frame of each step's list.
    # If this starts failing, Gymnasium records list modes whole and RecordHopVideo can go.
    _, hops, frames = _record(RecordVideo, tmp_path / "gym", max_hops=3)
    assert frames == 1 + hops


def test_record_hop_video_needs_rgb_array_list(tmp_path) -> None:
    with pytest.raises(ValueError, match="render_mode must be 'rgb_array_list'"):
        RecordHopVideo(gym.make("SlipHopper-v0", render_mode="rgb_array", **SMALL), str(tmp_path))


def test_each_landing_is_drawn_at_its_floor_with_visual_geoms_only() -> None:
    """A rough run, rendered and not: the same hops; the rendering model's slabs sit at each landing's floor
    under its footfall and never collide, the moving physics floor is not drawn."""
    import mujoco

    from slip_env.scenery import HIDDEN_GROUP, LandingMarks

    rough = {"disturbances.terrain_step_std_m": 0.03, **SMALL}
    rendered, plain = SlipHopperEnv(render_mode="rgb_array_list", **rough), SlipHopperEnv(**rough)
    assert LandingMarks.of(plain.model) is None  # no rendering: the plain model
    marks = rendered.unwrapped.renderer.marks
    m = rendered.model
    assert all(m.geom_contype[g] == 0 and m.geom_conaffinity[g] == 0 for g in (*marks.slabs, marks.ahead))
    floor = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "floor")
    assert m.geom_group[floor] == HIDDEN_GROUP and plain.model.geom_group[floor] == 0
    policy = make_policy("tmm", plain)
    obs_r, _ = rendered.reset(seed=1, options={"target_speed": 2.0})
    obs_p, _ = plain.reset(seed=1, options={"target_speed": 2.0})
    grounds = []
    for _ in range(4):
        action, _ = policy.predict(obs_p)
        obs_r, *_, info = rendered.step(action)
        obs_p, *_ = plain.step(action)
        np.testing.assert_array_equal(obs_r, obs_p)  # the slabs change nothing of the hop
        rendered.render()
        slab = marks.slabs[marks.landing]
        top = m.geom_pos[slab, 2] + m.geom_size[slab, 2]
        assert top == pytest.approx(info["ground_height_m"], abs=1e-9)
        assert marks.touched and marks.left_m[marks.landing] < marks.landing_x_m < marks.right_m[marks.landing]
        grounds.append(info["ground_height_m"])
    assert len(set(grounds)) == len(grounds)  # rough: each landing its own floor
    viewer = rendered.mujoco_renderer._viewers["rgb_array"]
    assert viewer.vopt.flags[mujoco.mjtVisFlag.mjVIS_CONTACTFORCE]  # the ground's force drawn at the foot
    with pytest.raises(ValueError, match="^state"):
        plain.set_state(rendered.get_state())  # the two models differ by the slabs
    rendered.close()


def test_the_camera_follows_the_torso_at_a_fixed_height() -> None:
    env = SlipHopperEnv(render_mode="rgb_array", **SMALL)
    env.reset(seed=0, options={"target_speed": 2.0})
    env.step(ACTION)
    d, ids = env.data, env.sim.ids
    assert d.cam_xpos[ids.camera, 2] != CAMERA_HEIGHT_M  # the model's trackcom camera rides with the body
    env.render()
    # Beside the torso at the fixed height: the ground stays still in the frame, the hop shows.
    assert d.cam_xpos[ids.camera, 2] == CAMERA_HEIGHT_M and d.cam_xpos[ids.camera, 0] == d.xpos[ids.torso_body, 0]
    env.close()
