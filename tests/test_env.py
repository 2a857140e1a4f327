"""SlipHopper-v0 conventions: checkers, determinism, vector envs, pickling, actions, resets, info."""

import math
import pickle

import gymnasium as gym
import numpy as np
import pytest
from checker_messages import checker_messages, deliberate_fragments
from falling import step_until_it_falls
from gymnasium.utils.env_checker import check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env

import slip_env
from slip_env.hopper import DELIBERATE_CHECKER_WARNINGS, SlipHopperEnv
from slip_env.info import TERMINATIONS
from slip_env.profiles import ConstantProfile, MultistepProfile
from slip_model import observation as obs_layout

INFO_KEYS = {
    "hop", "time", "stance_time", "touchdown_angle", "liftoff_angle", "sweep_angle", "asymmetry", "apex_height",
    "forward_speed", "target_speed", "touchdown_vertical_speed", "max_compression", "peak_leg_force", "stiffness",
    "commanded_touchdown_angle", "action_clipped", "termination", "reward_speed", "reward_sweep", "x_position",
}  # fmt: skip
GOOD_ACTION = np.array([7402.0, 0.34], dtype=np.float32)


def test_gym_make_and_registration() -> None:
    env = gym.make("SlipHopper-v0")
    assert isinstance(env.unwrapped, SlipHopperEnv)
    assert slip_env.ENV_ID == "SlipHopper-v0"
    assert env.observation_space.shape == (obs_layout.OBSERVATION_SIZE,)
    assert env.observation_space.dtype == np.float32
    assert env.action_space.dtype == np.float32
    env.close()


def _fragments_of(messages: list[str]) -> list[str]:
    return deliberate_fragments(messages, DELIBERATE_CHECKER_WARNINGS)


def test_checker_warnings_are_documented_in_the_env_docstring() -> None:
    docstring = " ".join(SlipHopperEnv.__doc__.split())
    for fragment in DELIBERATE_CHECKER_WARNINGS:
        assert fragment in docstring


@pytest.mark.parametrize(
    ("normalize_actions", "expected"),
    [(False, [0, 2, 3]), (True, [2, 3])],
    ids=["si", "normalized"],
)
def test_gymnasium_checker(normalize_actions: bool, expected: list[int]) -> None:
    # The render check would open a window for "human" mode; test_env_video.py checks the off-screen modes.
    env = gym.make("SlipHopper-v0", normalize_actions=normalize_actions).unwrapped
    messages = checker_messages(lambda: check_env(env, skip_render_check=True))
    assert _fragments_of(messages) == [DELIBERATE_CHECKER_WARNINGS[i] for i in expected]


@pytest.mark.parametrize(("normalize_actions", "expected"), [(False, [1]), (True, [])], ids=["si", "normalized"])
def test_sb3_checker(normalize_actions: bool, expected: list[int]) -> None:
    env = SlipHopperEnv(normalize_actions=normalize_actions)
    messages = checker_messages(lambda: sb3_check_env(env, warn=True))
    assert _fragments_of(messages) == [DELIBERATE_CHECKER_WARNINGS[i] for i in expected]


def _rollout(env: gym.Env, actions: np.ndarray, seed: int) -> list[np.ndarray]:
    obs, _ = env.reset(seed=seed)
    trace = [obs]
    for action in actions:
        obs, reward, terminated, truncated, info = env.step(action)
        trace.append(np.append(obs, [reward, info["time"], info["x_position"]]))
        if terminated or truncated:
            obs, _ = env.reset()
            trace.append(obs)
    return trace


def test_same_seed_same_actions_same_trajectory() -> None:
    rng = np.random.default_rng(0)
    env = SlipHopperEnv()
    env.action_space.seed(0)
    actions = np.stack([env.action_space.sample() for _ in range(6)])
    actions[:, 0] = rng.uniform(5e3, 1.5e4, size=6)
    a = _rollout(SlipHopperEnv(), actions, seed=3)
    b = _rollout(SlipHopperEnv(), actions, seed=3)
    assert len(a) == len(b)
    for x, y in zip(a, b, strict=True):
        np.testing.assert_array_equal(x, y)


def test_reset_seed_randomises_target_and_start() -> None:
    env = SlipHopperEnv()
    obs1, info1 = env.reset(seed=1)
    obs2, info2 = env.reset(seed=2)
    cfg = env.config.env
    for info in (info1, info2):
        assert cfg.target_speed_min_m_per_s <= info["target_speed"] <= cfg.target_speed_max_m_per_s
        assert abs(info["initial_speed"] - info["target_speed"]) <= cfg.initial_speed_noise_m_per_s + 1e-9
    assert info1["target_speed"] != info2["target_speed"]
    np.testing.assert_array_equal(env.reset(seed=1)[0], obs1)


@pytest.mark.parametrize("mode", ["sync", "async"])
def test_vector_envs(mode: str) -> None:
    envs = gym.make_vec("SlipHopper-v0", num_envs=2, vectorization_mode=mode)
    try:
        obs, _ = envs.reset(seed=0)
        assert obs.shape == (2, obs_layout.OBSERVATION_SIZE)
        obs, reward, terminated, truncated, info = envs.step(np.stack([GOOD_ACTION, GOOD_ACTION]))
        assert obs.shape == (2, obs_layout.OBSERVATION_SIZE)
        assert reward.shape == (2,)
        assert np.isfinite(obs).all()
    finally:
        envs.close()


def test_pickled_env_steps_identically() -> None:
    env = SlipHopperEnv()
    env.reset(seed=5, options={"target_speed": 2.0})
    env.step(GOOD_ACTION)
    clone = pickle.loads(pickle.dumps(env))
    for _ in range(3):
        a = env.step(GOOD_ACTION)
        b = clone.step(GOOD_ACTION)
        np.testing.assert_array_equal(a[0], b[0])
        assert a[1:4] == b[1:4]
        assert a[4] == b[4] or all(a[4][k] == b[4][k] or (a[4][k] != a[4][k]) for k in a[4])


@pytest.mark.parametrize("index", [0, 1])
@pytest.mark.parametrize("bad", [float("nan"), float("inf"), -float("inf")])
def test_non_finite_action_raises_naming_element(index: int, bad: float) -> None:
    env = SlipHopperEnv()
    env.reset(seed=0)
    action = GOOD_ACTION.copy()
    action[index] = bad
    name = ("stiffness", "touchdown_angle")[index]
    with pytest.raises(ValueError, match=rf"action\[{index}\] \({name}\)"):
        env.step(action)


def test_out_of_bounds_action_is_clipped_and_flagged() -> None:
    env = SlipHopperEnv()
    env.reset(seed=0, options={"target_speed": 2.0})
    *_, info = env.step(np.array([1e9, 0.34], dtype=np.float32))
    assert info["action_clipped"] is True
    assert info["stiffness"] == pytest.approx(env.config.env.stiffness_max_n_per_m)
    env.reset(seed=0, options={"target_speed": 2.0})
    *_, info = env.step(GOOD_ACTION)
    assert info["action_clipped"] is False
    assert info["stiffness"] == pytest.approx(float(GOOD_ACTION[0]))


def test_info_keys_and_units() -> None:
    env = SlipHopperEnv()
    obs, _ = env.reset(seed=0, options={"target_speed": 2.0})
    apex_height = float(obs[obs_layout.APEX_HEIGHT])
    obs, reward, terminated, truncated, info = env.step(GOOD_ACTION)
    assert set(info) >= INFO_KEYS
    assert not terminated and info["termination"] is None
    assert info["hop"] == 0 and info["target_speed"] == 2.0
    assert 0.05 < info["stance_time"] < 0.5
    assert info["sweep_angle"] == pytest.approx(info["touchdown_angle"] + info["liftoff_angle"])
    assert info["asymmetry"] == pytest.approx(info["liftoff_angle"] - info["touchdown_angle"])
    assert info["forward_speed"] == pytest.approx(float(obs[obs_layout.FORWARD_SPEED]), rel=1e-5)
    assert info["apex_height"] == pytest.approx(float(obs[obs_layout.APEX_HEIGHT]), rel=1e-5)
    assert info["touchdown_angle"] == pytest.approx(float(obs[obs_layout.LAST_TOUCHDOWN_ANGLE]), rel=1e-5)
    # The ballistic fall from the apex (vz = 0) to a leg of rest length 0.6 m at the landed angle, g = 9.81:
    # within 3 % (the foot meets the floor with the leg up to ~5 mm beyond rest length, the landing's timing).
    fall_m = apex_height - 0.6 * math.cos(info["touchdown_angle"])
    assert info["touchdown_vertical_speed"] == pytest.approx(-math.sqrt(2.0 * 9.81 * fall_m), rel=0.03)
    # The leg force peaks between the spring's k x_max (at maximum compression, no push yet: this apex is
    # below the target, so no brake) and k x_max plus the push limit; the push is re-aimed every control
    # period of the rebound and may end as a hold-back (<= 0).
    spring_n = info["stiffness"] * info["max_compression"]
    assert info["max_compression"] > 0 and info["thrust_force"] <= env.config.controller.thrust_max_n
    assert spring_n * (1 - 1e-9) <= info["peak_leg_force"] <= spring_n + env.config.controller.thrust_max_n


def test_each_reward_term_is_its_hand_value() -> None:
    """The Rewards section's formulas with configs/hopper.yaml's weights, by hand, on a hop and a fall."""
    env = SlipHopperEnv()
    cfg = env.config.env
    # The weights and scales of configs/hopper.yaml, written out (a changed default shows here).
    assert (cfg.reward_speed_weight, cfg.reward_speed_scale_m_per_s, cfg.reward_sweep_weight) == (1.0, 0.5, 0.5)
    assert (cfg.reward_height_weight, cfg.reward_height_scale_m, cfg.reward_alive_weight) == (0.2, 0.05, 0.1)
    assert (cfg.apex_height_target_m, cfg.termination_penalty) == (0.7, 10.0)
    env.reset(seed=0, options={"target_speed": 2.0})
    for _ in range(3):
        _, reward, terminated, _, info = env.step(GOOD_ACTION)
        assert not terminated
        u, h = info["forward_speed"], info["apex_height"]
        theta_max_rad = math.radians(15.0 + (30.0 - 15.0) * (2.0 - 1.0) / (3.0 - 1.0))  # 22.5 deg at 2 m/s
        sweep = info["touchdown_angle"] + info["liftoff_angle"]
        hand = {
            "reward_speed": 1.0 * math.exp(-(((u - 2.0) / 0.5) ** 2)),
            "reward_sweep": 0.5 * min(max(sweep / (2.0 * theta_max_rad), 0.0), 1.0),
            "reward_height": 0.2 * math.exp(-(((h - 0.7) / 0.05) ** 2)),
            "reward_alive": 0.1,
            "reward_termination": 0.0,
            "reward_energy": 0.0,  # energy_cost_weight 0 by default
        }
        for name, value in hand.items():
            assert info[name] == pytest.approx(value, rel=1e-9, abs=1e-12), name
        assert reward == pytest.approx(sum(hand.values()), rel=1e-9)
    # A fall earns the penalty alone.
    reward, info = step_until_it_falls(env)
    assert {k: v for k, v in info.items() if k.startswith("reward_")} == {
        "reward_speed": 0.0, "reward_sweep": 0.0, "reward_height": 0.0, "reward_alive": 0.0,
        "reward_termination": -10.0, "reward_energy": 0.0,
    }
    assert reward == -10.0


def test_speed_profile_truncates_and_sets_targets() -> None:
    env = SlipHopperEnv()
    obs, _ = env.reset(seed=0, options={"speed_profile": MultistepProfile((2.0, 2.5), 2), "initial_speed": 2.0})
    assert obs[obs_layout.TARGET_SPEED] == 2.0
    targets, truncated = [], False
    for _ in range(4):
        obs, _, terminated, truncated, info = env.step(GOOD_ACTION)
        targets.append(info["target_speed"])
        assert not terminated, f"the hand-picked action fell ({info['termination']})"
    assert targets == [2.0, 2.0, 2.5, 2.5]
    assert truncated


def test_max_hops_truncates() -> None:
    env = SlipHopperEnv(max_hops=2)
    env.reset(seed=0, options={"speed_profile": ConstantProfile(2.0)})
    assert env.step(GOOD_ACTION)[3] is False
    assert env.step(GOOD_ACTION)[3] is True


def test_bad_reset_options() -> None:
    env = SlipHopperEnv()
    with pytest.raises(ValueError, match="target_sped"):
        env.reset(options={"target_sped": 1.0})
    with pytest.raises(ValueError, match="speed_profile"):
        env.reset(options={"speed_profile": 3.0})
    with pytest.raises(ValueError, match="speed"):
        env.reset(options={"target_speed": -1.0})


def test_termination_is_named() -> None:
    env = SlipHopperEnv()
    env.reset(seed=0, options={"target_speed": 2.0})
    # A stiff leg planted far ahead at speed throws the hopper over: it must end, by a known name.
    for _ in range(50):
        *_, terminated, truncated, info = env.step(np.array([1e3, 0.0], dtype=np.float32))
        if terminated:
            break
    assert terminated
    assert info["termination"] in TERMINATIONS


@pytest.mark.slow  # off-screen rendering
def test_rgb_array_renders_the_present_frame_and_nothing_during_a_hop() -> None:
    env = SlipHopperEnv(render_mode="rgb_array", render_width=64, render_height=48)
    env.reset(seed=0, options={"target_speed": 2.0})
    frame = env.render()
    assert frame.shape == (48, 64, 3) and frame.dtype == np.uint8
    calls = []
    render = env.mujoco_renderer.render
    env.mujoco_renderer.render = lambda *args, **kwargs: calls.append(args) or render(*args, **kwargs)
    env.step(GOOD_ACTION)
    assert calls == [], "rgb_array mode must not render during a hop"
    assert not np.array_equal(env.render(), frame), "the frame after a hop shows the hopper somewhere else"
    assert len(calls) == 1
    env.close()


@pytest.mark.slow
def test_video_command_writes_a_gif(tmp_path) -> None:
    from slip_bench.cli import main

    out = tmp_path / "run.gif"
    argv = ["video", "--policy", "random", "--hops", "2", "--out", str(out), "--width", "64", "--height", "48"]
    assert main(argv) == 0
    assert out.stat().st_size > 0


@pytest.mark.slow
def test_video_never_replaces_a_file_without_force(tmp_path, capsys: pytest.CaptureFixture[str]) -> None:
    from slip_bench.cli import main

    mine = tmp_path / "mine.gif"
    mine.write_bytes(b"the user's own file")
    argv = ["video", "--policy", "random", "--hops", "1", "--out", str(mine), "--width", "64", "--height", "48"]
    assert main(argv) == 2
    assert "--force" in capsys.readouterr().err
    assert mine.read_bytes() == b"the user's own file"
    assert main([*argv, "--force"]) == 0
    assert mine.read_bytes() != b"the user's own file"


def test_video_unknown_policy_is_a_clear_error() -> None:
    from evaluation.video import make_video_policy
    from slip_common.config import ConfigError

    with pytest.raises(ConfigError, match="unknown policy 'pid'"):
        make_video_policy("pid", SlipHopperEnv(), 2.0, 0)


@pytest.mark.slow
def test_video_named_policy_and_bad_suffix(tmp_path, capsys: pytest.CaptureFixture[str]) -> None:
    from slip_bench.cli import main

    out = tmp_path / "tmm.gif"
    assert main(["video", "--policy", "tmm", "--hops", "1", "--out", str(out), "--width", "64", "--height", "48"]) == 0
    assert out.stat().st_size > 0
    assert main(["video", "--hops", "1", "--out", str(tmp_path / "run.avi")]) == 2
    assert ".gif or .mp4" in capsys.readouterr().err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["tmm.gif"]


def test_seeds_perturb_a_profile_start_and_exact_start_is_possible() -> None:
    from slip_env.profiles import make_profile

    env = SlipHopperEnv()
    options = {"speed_profile": make_profile("paper")}
    first = env.reset(seed=0, options=options)[0]
    assert not np.array_equal(first, env.reset(seed=1, options=options)[0])
    np.testing.assert_array_equal(first, env.reset(seed=0, options=options)[0])
    cfg = env.config.env
    assert abs(first[0] - 1.0) <= cfg.initial_speed_noise_m_per_s
    assert abs(first[1] - cfg.apex_height_target_m) <= cfg.initial_height_noise_m
    exact = SlipHopperEnv(initial_speed_noise_m_per_s=0.0, initial_height_noise_m=0.0)
    obs = exact.reset(seed=5, options=options)[0]
    assert obs[0] == 1.0 and obs[1] == pytest.approx(cfg.apex_height_target_m)
