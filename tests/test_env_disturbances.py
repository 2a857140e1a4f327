"""The env's disturbances (slip_env/disturbances.py): validated keywords, seeded draws, and what each does in MuJoCo.

The physical checks compare against MuJoCo's own quantities: the floor geom's world position, the
horizontal momentum of the whole hopper (``subtree_linvel`` x subtree mass), and the joint spring force
MuJoCo applies (``qfrc_spring``) over the leg's compression.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest
from frame_probes import EveryPeriod
from golden_reference import golden_module

from slip_common.config import ConfigError
from slip_env.disturbances import (
    CLIP_SIGMAS,
    DISTURBANCE_BOUNDS,
    MEASURED_OBSERVATION_ELEMENTS,
    DisturbanceConfig,
    DisturbanceDraws,
)
from slip_env.hop_state import HopCommand
from slip_env.hopper import SlipHopperEnv
from slip_model import observation as obs_layout

#: Every disturbance on: the disturbed golden hops' setting (benchmarks/golden_hops.py).
ALL_ON = golden_module().ALL_DISTURBANCES
#: A fixed action (stiffness N/m, touchdown angle rad): the tests compare hops of the same command.
ACTION = np.array([2.0e4, 0.3], dtype=np.float32)


# --- validation -------------------------------------------------------------------------------
@pytest.mark.parametrize("name", sorted(DISTURBANCE_BOUNDS))
@pytest.mark.parametrize("value", [-0.1, math.nan, math.inf, "0.1", True, None])
def test_a_bad_value_is_an_error_naming_the_keyword(name: str, value: object) -> None:
    with pytest.raises(ValueError, match=name):
        SlipHopperEnv(**{name: value})


@pytest.mark.parametrize("value", [1.5, 2.0])
def test_a_probability_above_one_is_an_error(value: float) -> None:
    with pytest.raises(ConfigError, match=r"push_probability must be in \[0, 1\]"):
        SlipHopperEnv(push_probability=value)


def test_keywords_are_a_config_section_and_gym_make_keywords() -> None:
    dotted = SlipHopperEnv(**{"disturbances.push_impulse_n_s": 5.0, "disturbances.push_probability": 1.0})
    bare = SlipHopperEnv(push_impulse_n_s=5.0, push_probability=1.0)
    expected = DisturbanceConfig(push_impulse_n_s=5.0, push_probability=1.0)
    assert dotted.config.disturbances == bare.config.disturbances == expected
    assert SlipHopperEnv().config.disturbances == DisturbanceConfig()  # the shipped file: all off
    assert not DisturbanceConfig().any_on


# --- the draws --------------------------------------------------------------------------------
def test_ground_heights_are_normal_with_the_std_clipped_at_three_sigma() -> None:
    draws = DisturbanceDraws(DisturbanceConfig(terrain_step_std_m=0.04), np.random.default_rng(7))
    heights = np.array([draws.hop(0.4).ground_height_m for _ in range(4000)])
    assert np.max(np.abs(heights)) <= CLIP_SIGMAS * 0.04
    assert np.std(heights) == pytest.approx(0.04, rel=0.05)  # clipping at 3 sigma removes 0.3 % of the mass
    assert abs(np.mean(heights)) < 0.004


def test_push_probability_sign_and_moment() -> None:
    config = DisturbanceConfig(push_impulse_n_s=20.0, push_probability=0.3)
    draws = DisturbanceDraws(config, np.random.default_rng(11))
    hops = [draws.hop(0.5) for _ in range(3000)]
    pushed = [h for h in hops if h.push_impulse_n_s != 0.0]
    assert len(pushed) / len(hops) == pytest.approx(0.3, abs=0.03)
    assert {abs(h.push_impulse_n_s) for h in pushed} == {20.0}
    assert np.mean([h.push_impulse_n_s > 0 for h in pushed]) == pytest.approx(0.5, abs=0.05)
    delays = np.array([h.push_delay_s for h in pushed])
    assert delays.min() >= 0.0 and delays.max() < 0.5
    assert all(math.isinf(h.push_delay_s) for h in hops if h.push_impulse_n_s == 0.0)


def test_one_seed_meets_the_same_standard_draws_at_every_magnitude() -> None:
    """Common random numbers: the magnitude scales the disturbance, the seed alone sets its shape."""
    small = DisturbanceDraws(DisturbanceConfig(terrain_step_std_m=0.01, stiffness_error_std=0.1),
                             np.random.default_rng(3))
    large = DisturbanceDraws(DisturbanceConfig(terrain_step_std_m=0.05, stiffness_error_std=0.3),
                             np.random.default_rng(3))
    for _ in range(20):
        a, b = small.hop(0.4), large.hop(0.4)
        assert b.ground_height_m == pytest.approx(5.0 * a.ground_height_m, rel=1e-12, abs=1e-15)
        assert b.stiffness_factor - 1.0 == pytest.approx(3.0 * (a.stiffness_factor - 1.0), rel=1e-12, abs=1e-15)


# --- sensing noise (an observation at reset: no physics) --------------------------------------
def test_observation_noise_is_relative_on_the_measured_elements_only() -> None:
    std = 0.05
    clean, _ = SlipHopperEnv().reset(seed=4, options={"target_speed": 5.0})
    noisy, _ = SlipHopperEnv(observation_noise_std=std).reset(seed=4, options={"target_speed": 5.0})
    measured = list(MEASURED_OBSERVATION_ELEMENTS)
    nonzero = clean[measured] != 0.0  # body pitch and its rate are exactly 0 at a reset: relative noise keeps them
    ratio = noisy[measured][nonzero] / clean[measured][nonzero]
    finite = np.isfinite(ratio)
    assert np.all(np.abs(ratio[finite] - 1.0) <= CLIP_SIGMAS * std + 1e-6)
    assert np.any(np.abs(ratio[finite] - 1.0) > 1e-3)  # the noise is there
    assert noisy[obs_layout.TARGET_SPEED] == clean[obs_layout.TARGET_SPEED]
    # The derived element is recomputed from the noisy measurements, as the robot would.
    expected = obs_layout.touchdown_vertical_speed(
        float(noisy[obs_layout.APEX_HEIGHT]), float(noisy[obs_layout.LAST_TOUCHDOWN_ANGLE]), 0.6, 9.81
    )
    assert noisy[obs_layout.NEXT_TOUCHDOWN_VERTICAL_SPEED] == pytest.approx(expected, rel=1e-5)


def test_disturbances_leave_the_start_of_an_episode_as_it_was() -> None:
    """The disturbance generator is seeded after the start's draws: the same start state from a seed."""
    plain = SlipHopperEnv()
    disturbed = SlipHopperEnv(**ALL_ON)
    _, info_plain = plain.reset(seed=21)
    _, info_disturbed = disturbed.reset(seed=21)
    assert info_plain == info_disturbed
    assert np.array_equal(plain.data.qpos, disturbed.data.qpos)
    assert np.array_equal(plain.data.qvel, disturbed.data.qvel)


# --- physics ----------------------------------------------------------------------------------
def _touchdown(env: SlipHopperEnv, ground_m: float) -> tuple[float, float]:
    """(time after the apex s, vertical speed m/s) of the touchdown of one hop onto a floor at ``ground_m``."""
    env.reset(seed=0, options={"target_speed": 5.0})
    env.sim.set_ground_height(ground_m)
    start = float(env.data.time)
    env.sim.run_hop(HopCommand(float(ACTION[0]), float(ACTION[1]), 0.0))
    record = env.sim.hop_state[0]
    return float(record["touchdown_time_s"]) - start, float(record["touchdown_vertical_speed_m_per_s"])


@pytest.mark.slow
def test_a_landing_on_lower_ground_comes_later_and_faster() -> None:
    env = SlipHopperEnv(initial_speed_noise_m_per_s=0.0, initial_height_noise_m=0.0)
    grounds = [0.03, 0.0, -0.02, -0.05, -0.08]  # m: a step up, the flat floor, three drops
    landings = [_touchdown(env, g) for g in grounds]
    times = [t for t, _ in landings]
    speeds = [-vz for _, vz in landings]
    assert all(b > a for a, b in zip(times, times[1:], strict=False)), times
    assert all(b > a for a, b in zip(speeds, speeds[1:], strict=False)), speeds
    # Hand calculation: a body that falls Delta further from rest at the apex lands at most
    # sqrt(v0^2 + 2 g Delta) (the leg can only shorten while it waits for the ground, so the hip falls <= Delta).
    flat = speeds[1]
    for ground, speed in zip(grounds[2:], speeds[2:], strict=True):
        bound = math.sqrt(flat**2 + 2.0 * 9.81 * -ground)
        assert flat < speed <= bound * 1.01, (ground, speed, bound)


@pytest.mark.slow
def test_the_floor_is_moved_in_mujoco_and_heights_are_measured_from_it() -> None:
    env = SlipHopperEnv(terrain_step_std_m=0.03)
    obs, _ = env.reset(seed=5, options={"target_speed": 4.0})
    grounds = []
    for _ in range(4):
        obs, _, terminated, _, info = env.step(ACTION)
        assert not terminated, info["termination"]
        floor = env.sim.ids.floor_geom
        grounds.append(info["ground_height_m"])
        assert env.data.geom_xpos[floor, 2] == info["ground_height_m"] == env.model.geom_pos[floor, 2]
        # The apex height is the hip above the ground it stands on.
        assert info["apex_height"] == pytest.approx(env.data.qpos[env.sim.ids.qpos_z] - info["ground_height_m"])
        assert obs[obs_layout.APEX_HEIGHT] == pytest.approx(info["apex_height"], rel=1e-6)
    assert len(set(grounds)) == 4 and max(abs(g) for g in grounds) <= 0.09


def _horizontal_momentum(env: SlipHopperEnv) -> float:
    """The whole hopper's horizontal momentum, N s, from MuJoCo: subtree COM velocity x subtree mass."""
    m, d = env.model, env.data
    mujoco.mj_forward(m, d)
    mujoco.mj_subtreeVel(m, d)
    torso = env.sim.ids.torso_body
    return float(d.subtree_linvel[torso, 0] * m.body_subtreemass[torso])


@pytest.mark.slow
def test_a_push_changes_the_horizontal_momentum_by_the_impulse() -> None:
    """Pushed in the ascent's flight, where no external horizontal force acts: at the apex the pushed
    hopper carries the impulse more momentum than the unpushed one. Tolerance 1e-4 relative (2.5e-3 N s):
    semi-implicit Euler with a configuration-dependent mass matrix lets the flight momentum drift by
    ~1e-3 N s as the leg swings (measured), and the two legs swing a little differently after the push."""
    impulse = 25.0
    plain, pushed = SlipHopperEnv(), SlipHopperEnv()
    for env in (plain, pushed):
        env.reset(seed=3, options={"target_speed": 4.0})
    start = float(plain.data.time)
    plain.sim.run_hop(HopCommand(float(ACTION[0]), float(ACTION[1]), 0.0))
    record = plain.sim.hop_state[0]
    liftoff_delay = float(record["touchdown_time_s"] + record["stance_time_s"]) - start
    # Pushed in the ascent's flight: from there to the apex no external horizontal force acts.
    hop = pushed.sim.run_hop(HopCommand(float(ACTION[0]), float(ACTION[1]), 0.0, push_delay_s=liftoff_delay + 0.02,
                                        push_impulse_n_s=impulse))
    assert hop.push_impulse_n_s == impulse
    assert start + liftoff_delay + 0.02 <= hop.push_time_s < start + liftoff_delay + 0.0211
    difference = _horizontal_momentum(pushed) - _horizontal_momentum(plain)
    assert difference == pytest.approx(impulse, rel=1e-4)


@pytest.mark.slow
def test_pushes_are_reported_signed_and_zero_when_none() -> None:
    env = SlipHopperEnv(push_impulse_n_s=15.0, push_probability=0.5)
    env.reset(seed=2, options={"target_speed": 4.0})
    seen = []
    for _ in range(6):
        _, _, terminated, _, info = env.step(ACTION)
        seen.append(info["push_impulse_n_s"])
        assert (info["push_impulse_n_s"] == 0.0) == math.isinf(info["push_time_s"])
        if terminated:
            break
    assert set(seen) <= {0.0, 15.0, -15.0} and 0.0 in seen and len(set(seen)) >= 2


@pytest.mark.slow
def test_the_realised_spring_is_the_one_mujoco_integrates() -> None:
    env = SlipHopperEnv(stiffness_error_std=0.2)
    env.reset(seed=8, options={"target_speed": 4.0})
    sim = env.sim
    ratios: list[float] = []

    def measure() -> None:  # in the stance: MuJoCo's spring force over the compression it acts on
        mujoco.mj_forward(sim.model, sim.data)
        compression = float(sim.data.qpos[sim.ids.qpos_leg])
        if compression > 0.01:
            ratios.append(-float(sim.data.qfrc_spring[sim.ids.dof_leg]) / compression)

    run_hop = sim.run_hop
    sim.run_hop = lambda command, _frames: run_hop(command, EveryPeriod(float(sim.data.time), 1e-3, measure))
    _, _, terminated, _, info = env.step(ACTION)
    assert not terminated
    assert info["stiffness"] == pytest.approx(float(ACTION[0]))  # the command
    assert abs(info["realised_stiffness"] / info["stiffness"] - 1.0) > 0.01
    assert len(ratios) > 10
    assert np.allclose(ratios, info["realised_stiffness"], rtol=1e-9)


@pytest.mark.slow
def test_the_landed_angle_follows_the_offset_command() -> None:
    env = SlipHopperEnv(touchdown_angle_error_std_deg=3.0)
    env.reset(seed=6, options={"target_speed": 4.0})
    offsets, errors = [], []
    for _ in range(5):
        _, _, terminated, _, info = env.step(ACTION)
        assert not terminated
        offsets.append(info["touchdown_angle_error_rad"])
        errors.append(info["touchdown_angle"] - (info["commanded_touchdown_angle"] + info["touchdown_angle_error_rad"]))
    assert max(abs(o) for o in offsets) > math.radians(1.0)  # the offsets are real ...
    assert max(abs(e) for e in errors) < math.radians(1.0)  # ... and the leg lands at them (as test_env_physics)


@pytest.mark.slow
def test_disturbed_episodes_are_deterministic_by_seed() -> None:
    # An exact start (no start noise, exact initial speed): two seeds start from the same state, so any
    # difference between their episodes is the disturbances', which must follow reset(seed).
    exact = {**ALL_ON, "initial_speed_noise_m_per_s": 0.0, "initial_height_noise_m": 0.0}

    def run(seed: int) -> tuple[tuple, list[tuple]]:
        env = SlipHopperEnv(**exact)
        obs, _ = env.reset(seed=seed, options={"target_speed": 4.0, "initial_speed": 4.0})
        start = (*map(float, env.data.qpos), *map(float, env.data.qvel))
        rows = []
        for _ in range(3):
            obs, reward, terminated, _, info = env.step(ACTION)
            rows.append((info["ground_height_m"], info["push_impulse_n_s"], info["push_time_s"],
                         info["realised_stiffness"], info["touchdown_angle_error_rad"], *obs, reward))
            if terminated:
                break
        return start, rows

    start_9, rows_9 = run(9)
    start_10, rows_10 = run(10)
    assert run(9) == (start_9, rows_9)
    assert start_9 == start_10  # the same start state ...
    # ... and different disturbances from the first hop on (drawn from the seed, not from the start state).
    assert rows_9[0][:5] != rows_10[0][:5] and rows_9[0][3] != rows_10[0][3]


def test_a_field_preset_sets_its_mix_and_a_key_of_its_own_wins() -> None:
    mild = SlipHopperEnv(field_preset="field-mild").config.disturbances
    assert (mild.terrain_step_std_m, mild.observation_noise_std, mild.stiffness_error_std) == (0.02, 0.03, 0.1)
    assert (mild.touchdown_angle_error_std_deg, mild.push_impulse_n_s, mild.push_probability) == (1.0, 20.0, 0.2)
    rough = SlipHopperEnv(field_preset="field-mild", terrain_step_std_m=0.04).config.disturbances
    assert rough.terrain_step_std_m == 0.04 and rough.push_impulse_n_s == 20.0
    harsh = SlipHopperEnv(**{"disturbances.field_preset": "field-harsh"}).config.disturbances
    assert harsh.terrain_step_std_m == 0.04 and harsh.push_probability == 0.3
    assert not SlipHopperEnv().config.disturbances.any_on


def test_an_unknown_field_preset_is_refused_by_name() -> None:
    with pytest.raises(ValueError, match=r"field_preset must be one of \['none', 'field-mild', 'field-harsh'\]"):
        SlipHopperEnv(field_preset="field-rough")
