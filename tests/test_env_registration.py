"""SlipHopperResidual-v0: registration without torch, TMM at zero residual, spec round trip, checkers,
and the env id strings other tools use (CleanRL's ``--env-id``)."""

import subprocess
import sys

import gymnasium as gym
import numpy as np
import pytest
from checker_messages import checker_messages, deliberate_fragments
from gymnasium.utils.env_checker import check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env

import slip_env
from agents.residual import (
    DELIBERATE_CHECKER_WARNINGS,
    RESIDUAL_OBSERVATION_SIZE,
    ResidualConfig,
    TMMResidualWrapper,
)
from baselines.policies import ClosedFormPolicy
from slip_model.observation import OBSERVATION_SIZE

ZERO = np.zeros(2, dtype=np.float32)


def _wrapper_chain(env: gym.Env) -> list[str]:
    names = []
    while isinstance(env, gym.Wrapper):
        names.append(type(env).__name__)
        env = env.env
    return [*names, type(env).__name__]


def test_import_registers_both_ids_without_importing_torch_or_agents() -> None:
    code = (
        "import sys, gymnasium as gym, slip_env\n"
        "heavy = ('torch', 'stable_baselines3', 'agents', 'agents.residual')\n"
        "print(sorted(m for m in heavy if m in sys.modules))\n"
        "print(sorted(i for i in gym.registry if i.startswith('SlipHopper')))\n"
        "gym.make('SlipHopperResidual-v0').close()\n"
        "print(sorted(m for m in heavy if m in sys.modules))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300, check=True)
    lines = out.stdout.strip().splitlines()
    assert lines == [
        "[]",
        "['SlipHopper-v0', 'SlipHopperResidual-v0']",
        "['agents', 'agents.residual']",  # gym.make imports the entry point, still without torch or SB3
    ]
    assert slip_env.RESIDUAL_ENV_ID == "SlipHopperResidual-v0"


def test_registered_residual_env_at_zero_residual_is_tmm_exactly() -> None:
    env = gym.make("SlipHopperResidual-v0", normalize_observation=False)
    assert _wrapper_chain(env) == ["OrderEnforcing", "TMMResidualWrapper", "SlipHopperEnv"]
    assert env.action_space == gym.spaces.Box(-1.0, 1.0, (2,), np.float32)
    assert env.observation_space.shape == (RESIDUAL_OBSERVATION_SIZE,)
    base = gym.make("SlipHopper-v0")
    tmm = ClosedFormPolicy("tmm", robot=base.unwrapped.robot, strategy=base.unwrapped.strategy)
    obs_r, _ = env.reset(seed=7, options={"target_speed": 3.0})
    obs_b, _ = base.reset(seed=7, options={"target_speed": 3.0})
    for _ in range(3):
        action, _ = tmm.predict(obs_b)
        np.testing.assert_array_equal(obs_r[OBSERVATION_SIZE:-1], action)
        obs_r, reward_r, _, _, info_r = env.step(ZERO)
        obs_b, reward_b, _, _, info_b = base.step(action)
        assert info_r["stiffness"] == info_b["stiffness"] == float(action[0])
        assert info_r["commanded_touchdown_angle"] == info_b["commanded_touchdown_angle"] == float(action[1])
        assert reward_r == reward_b
        assert info_r["residual_clipped"] is False


def test_residual_env_kwargs_reach_the_wrapper_and_the_base_env_and_are_checked() -> None:
    env = gym.make("SlipHopperResidual-v0", residual={"stiffness_scale": 0.1, "angle_scale_deg": 1.0}, max_hops=2)
    assert env.unwrapped.config.env.max_hops == 2
    assert env.env.config == ResidualConfig(stiffness_scale=0.1, angle_scale_deg=1.0)
    env.reset(seed=0, options={"target_speed": 2.0})
    *_, info = env.step(np.array([4.0, 0.0], dtype=np.float32))
    assert info["residual_clipped"] is True
    np.testing.assert_array_equal(info["residual"], [1.0, 0.0])
    assert info["stiffness"] == pytest.approx(info["tmm_stiffness"] * 1.1, rel=1e-6)
    with pytest.raises(ValueError, match="stiffness_scal"):
        gym.make("SlipHopperResidual-v0", residual={"stiffness_scal": 0.1})
    with pytest.raises(ValueError, match="max_hop"):
        gym.make("SlipHopperResidual-v0", max_hop=3)


def test_spec_recreates_the_residual_env() -> None:
    env = gym.make("SlipHopperResidual-v0", residual={"stiffness_scale": 0.2}, max_hops=5)
    clone = gym.make(env.spec)
    assert _wrapper_chain(clone) == _wrapper_chain(env)  # the wrapper is not applied twice
    assert clone.env.config == env.env.config == ResidualConfig(stiffness_scale=0.2)
    assert clone.unwrapped.config == env.unwrapped.config
    # A wrapper applied by hand is recorded in the spec too (RecordConstructorArgs) and rebuilt from it.
    manual = TMMResidualWrapper(gym.make("SlipHopper-v0", max_hops=4), ResidualConfig(angle_scale_deg=2.0))
    rebuilt = gym.make(manual.spec)
    assert _wrapper_chain(rebuilt) == ["TMMResidualWrapper", "OrderEnforcing", "SlipHopperEnv"]
    assert rebuilt.config == ResidualConfig(angle_scale_deg=2.0)
    assert rebuilt.unwrapped.config.env.max_hops == 4
    for a, b in ((env, clone), (manual, rebuilt)):
        obs_a, _ = a.reset(seed=2)
        obs_b, _ = b.reset(seed=2)
        np.testing.assert_array_equal(obs_a, obs_b)
        np.testing.assert_array_equal(a.step(ZERO + 0.5)[0], b.step(ZERO + 0.5)[0])


def _fragments_of(check) -> list[str]:
    return deliberate_fragments(checker_messages(check), DELIBERATE_CHECKER_WARNINGS)


def test_residual_env_passes_both_checkers_with_only_its_documented_warnings() -> None:
    docstring = " ".join(TMMResidualWrapper.__doc__.split())
    assert all(fragment in docstring for fragment in DELIBERATE_CHECKER_WARNINGS)
    env = gym.make("SlipHopperResidual-v0")
    assert _fragments_of(lambda: check_env(env, skip_render_check=True)) == [
        DELIBERATE_CHECKER_WARNINGS[2],
        DELIBERATE_CHECKER_WARNINGS[0],
        DELIBERATE_CHECKER_WARNINGS[1],
    ]
    assert _fragments_of(lambda: sb3_check_env(gym.make("SlipHopperResidual-v0"), warn=True)) == []


def _cleanrl_make_env(env_id: str, gamma: float, **env_kwargs):
    """CleanRL's ``make_env`` of ``cleanrl/ppo_continuous_action.py`` (vwxyzjn/cleanrl, the Gymnasium 1.x port
    of its open pull request #516, head 016ca33; master is still written for Gymnasium 0.29),
    without its video branch, with two differences, both needed on Gymnasium 1.4:

    - ``TransformObservation`` gets ``observation_space=None`` (the same space): CleanRL calls it with
      the function only, which Gymnasium 1.x refuses (``observation_space`` has no default);
    - ``env_kwargs`` go to ``gym.make`` (here a short ``max_hops``, for an episode end within the test).
    """

    def thunk():
        env = gym.make(env_id, **env_kwargs)
        env = gym.wrappers.FlattenObservation(env)
        env = gym.wrappers.RecordEpisodeStatistics(env)
        env = gym.wrappers.ClipAction(env)
        env = gym.wrappers.NormalizeObservation(env)
        env = gym.wrappers.TransformObservation(env, lambda obs: np.clip(obs, -10, 10), None)
        env = gym.wrappers.NormalizeReward(env, gamma=gamma)
        env = gym.wrappers.TransformReward(env, lambda reward: np.clip(reward, -10, 10))
        return env

    return thunk


def test_cleanrl_env_id_string_steps_through_cleanrl_wrapper_stack() -> None:
    # `python cleanrl/ppo_continuous_action.py --env-id slip_env:SlipHopperResidual-v0`: gym.make imports
    # the module named before the colon, then makes the env.
    max_hops = 3
    envs = gym.vector.SyncVectorEnv(
        [_cleanrl_make_env("slip_env:SlipHopperResidual-v0", 0.99, max_hops=max_hops) for _ in range(2)],
        autoreset_mode=gym.vector.AutoresetMode.SAME_STEP,
    )
    try:
        assert isinstance(envs.single_action_space, gym.spaces.Box)
        envs.single_action_space.seed(0)
        obs, _ = envs.reset(seed=1)
        episodes = []
        for _ in range(max_hops + 1):
            actions = np.stack([envs.single_action_space.sample() * 3.0 for _ in range(2)])  # some out of box
            obs, reward, terminations, truncations, infos = envs.step(actions)
            assert obs.shape == (2, RESIDUAL_OBSERVATION_SIZE) and np.isfinite(obs).all()
            assert np.all(np.abs(obs) <= 10) and np.isfinite(reward).all() and np.all(np.abs(reward) <= 10)
            if "final_info" in infos:
                over = np.nonzero(infos["final_info"]["_episode"])[0]
                episodes.extend(
                    (int(infos["final_info"]["episode"]["l"][i]), float(infos["final_info"]["episode"]["r"][i]))
                    for i in over
                )
        # Each env ends an episode after max_hops hops unless a hop terminated it earlier.
        assert len(episodes) >= 2
        assert all(1 <= length <= max_hops and np.isfinite(ret) for length, ret in episodes)
    finally:
        envs.close()


@pytest.mark.parametrize(
    "action", [[0.1], [0.1, 0.2, 0.3], None, {"k": 1}, [0.1, 0.3 + 0j], "action", [float("nan"), 0.0], np.zeros((2, 1))]
)
def test_a_malformed_residual_action_is_a_named_error(action) -> None:
    # Found by benchmarks/fuzz_env.py: the residual env reshaped the action before checking it
    # (TypeError on a dict or a complex entry, an unnamed reshape ValueError on a wrong length).
    env = gym.make("SlipHopperResidual-v0", max_hops=3)
    env.reset(seed=0)
    with pytest.raises(ValueError, match=r"^action"):
        env.step(action)


def test_normalize_actions_on_the_residual_env_is_refused_by_name() -> None:
    for value in (True, np.array([1.0, 2.0]), "yes"):
        with pytest.raises(ValueError, match="normalize_actions"):
            gym.make("SlipHopperResidual-v0", normalize_actions=value)
