"""Ground the robot cannot see: the scripted floor of ``reset(options={"ground_heights_m": ...})``, the rolling
ground of ``terrain_model: random_walk``, the in-hop controller's floor estimate from its own footfalls, and
curbs the model-based policies must run over (the hops of the nominal floor are the golden ones, unchanged)."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest

import slip_env  # noqa: F401
from baselines.registry import make_policy
from baselines.rollout import play
from slip_env.profiles import ConstantProfile

G = 9.81


def _run(policy_name: str, speed: float, hops: int, seed: int = 0, ground=None, **kwargs) -> list[dict]:
    """The infos of one constant-speed episode (until it ends), the policy planning on the nominal robot."""
    env = gym.make("SlipHopper-v0", max_hops=hops, **kwargs)
    policy = make_policy(policy_name, env)
    options = {"speed_profile": ConstantProfile(speed, hops)}
    if ground is not None:
        options["ground_heights_m"] = ground
    infos = [hop.info for hop in play(env, policy, seed, options)]
    env.close()
    return infos


@pytest.mark.parametrize(
    "value",
    [[], [float("nan")], ["0.1"], [0.31], [-0.5], [True], [1 + 1j], np.zeros((2, 2)), "0.1", {"h": 0.1}, 0.1, None],
)
def test_a_bad_scripted_ground_is_refused_by_name(value) -> None:
    env = gym.make("SlipHopper-v0")
    with pytest.raises(ValueError, match="ground_heights_m"):
        env.reset(seed=0, options={"target_speed": 3.0, "ground_heights_m": value})


@pytest.mark.slow
def test_the_scripted_floor_is_under_each_landing_and_the_last_height_holds() -> None:
    ground = [0.0, 0.02, -0.03]
    infos = _run("tmm", 4.0, 6, ground=ground)
    assert [info["ground_height_m"] for info in infos] == [0.0, 0.02, -0.03, -0.03, -0.03, -0.03]
    assert all(info["termination"] is None for info in infos)


@pytest.mark.slow
def test_a_random_walk_is_the_running_sum_of_the_independent_draws() -> None:
    """Common random numbers: the same seed draws the same normals, summed by the walk (1 mm std: both runs hold)."""
    bumps = _run("tmm", 4.0, 8, seed=3, terrain_step_std_m=0.001)
    walk = _run("tmm", 4.0, 8, seed=3, terrain_step_std_m=0.001, terrain_model="random_walk")
    assert len(bumps) == len(walk) == 8
    independent = np.array([info["ground_height_m"] for info in bumps])
    assert np.unique(independent).size == 8 and np.all(np.abs(independent) <= 0.003)
    assert [info["ground_height_m"] for info in walk] == pytest.approx(np.cumsum(independent), abs=1e-15)


def test_an_unknown_terrain_model_is_refused_by_name() -> None:
    with pytest.raises(ValueError, match="terrain_model"):
        gym.make("SlipHopper-v0", terrain_model="stairs")


@pytest.mark.slow
def test_the_floor_estimate_is_learnt_from_the_first_footfall_on_a_curb() -> None:
    """Planned on the nominal floor, the landing on a 5 cm drop comes late by the extra ballistic fall; the
    estimate then reads the drop from the leg's kinematics, and the next landings come on time."""
    drop = 0.05
    infos = _run("tmm", 5.0, 8, ground=[0.0, 0.0, 0.0, -drop])
    assert all(info["termination"] is None for info in infos)
    # The nominal floor: the estimate stays exactly where it started, and the landings come as planned.
    assert [info["ground_estimate_m"] for info in infos[:3]] == [0.0, 0.0, 0.0]
    assert all(abs(info["touchdown_timing_error_s"]) < 1e-3 for info in infos[:3])
    # The first landing on the curb is late, by about the time the body takes to fall the extra drop at the
    # measured touchdown speed (the shank, let go shortening at the planned instant, adds some), with the
    # leg held near the commanded angle (not whipped back to it, not retracted on).
    on_curb = infos[3]
    speed = abs(on_curb["touchdown_vertical_speed"])
    full_drop_lateness = (speed - math.sqrt(speed**2 - 2 * G * drop)) / G
    assert 0.5 * full_drop_lateness < on_curb["touchdown_timing_error_s"] < 1.5 * full_drop_lateness
    assert on_curb["touchdown_angle"] == pytest.approx(on_curb["commanded_touchdown_angle"], abs=math.radians(2.0))
    # The foot's height at touchdown is the floor to within the contact's penetration in one step.
    assert on_curb["ground_estimate_m"] == pytest.approx(-drop, abs=5e-4)
    assert all(abs(info["touchdown_timing_error_s"]) < 1e-3 for info in infos[4:])


@pytest.mark.slow
@pytest.mark.parametrize("policy_name", ["tmm", "hmm", "numerical", "table"])
@pytest.mark.parametrize("step_m", [-0.09, 0.06])
def test_model_based_policies_run_over_an_unseen_curb(policy_name: str, step_m: float) -> None:
    """A persistent step down of 9 cm (15 % of the leg) or up of 6 cm under landing 9, at 3, 6, 9 and 12 m/s:
    24 hops without a fall (benchmarks/curb_survival.py), but for the step down at 9 m/s under the numerical
    and the table policies: there the landing on the curb, 20 ms late from the 0.97 m apex, slides its foot
    50.5 mm, past the 50 mm of ``foot_slip_max_m`` (a known regression of the rising apex target; CHANGELOG)."""
    for speed in (3.0, 6.0, 9.0, 12.0):
        infos = _run(policy_name, speed, 24, ground=[0.0] * 8 + [step_m])
        if step_m < 0 and speed == 9.0 and policy_name in ("numerical", "table"):
            assert infos[-1]["termination"] == "foot_slip" and len(infos) == 9, (speed, len(infos))
            assert infos[-1]["foot_slip"] == pytest.approx(0.0505, abs=1e-3)
            continue
        assert len(infos) == 24 and infos[-1]["termination"] is None, (speed, infos[-1]["termination"])
        assert infos[-1]["ground_estimate_m"] == pytest.approx(step_m, abs=1e-3)


def test_a_footfall_moves_the_estimate_only_past_the_deadband() -> None:
    from slip_env import controller as law

    env = gym.make("SlipHopper-v0", ground_estimate_deadband_m=0.003)
    params = env.unwrapped.sim.controller_params[0]
    state = law.new_controller_state()[0]
    for foot_height, expected in [(-0.0002, 0.0), (0.0029, 0.0), (-0.004, -0.004), (-0.0065, -0.004),
                                  (-0.0071, -0.0071), (0.05, 0.05)]:
        law.on_footfall(params, state, foot_height)
        assert state["ground_estimate_m"] == expected, foot_height


@pytest.mark.slow
def test_an_early_touchdown_beyond_the_friction_angle_keeps_its_foot() -> None:
    """A 10 cm bump under landing 4 at 6 m/s: the numerical policy's leg, still waiting ahead of the commanded
    angle, lands 38 deg from the vertical, past the friction cone's 36.9 deg (mu = 0.75). Without the stance
    traction torque the spring's own force slid the foot 57 mm and the hop ended in a foot slip (at d100037:
    ``git worktree add /tmp/old d100037`` and this test's run there); with it the foot holds and the run goes on."""
    # The energy apex law at the fixed 0.7 m apex: the hops before the bump, hence its landing angle, are
    # those this scenario was measured on (the default laws land the same bump at 35 deg, inside the cone).
    infos = _run("numerical", 6.0, 8, ground=[0.0, 0.0, 0.0, 0.10, 0.0], apex_law="energy", apex_descent_ratio=0.0)
    on_bump = infos[3]
    assert on_bump["touchdown_angle"] > math.atan(0.75) + math.radians(1.0)
    assert on_bump["foot_slip"] < 0.03
    assert len(infos) == 8 and all(info["termination"] is None for info in infos)


def test_the_traction_torque_turns_the_ground_force_to_its_margin_inside_the_cone() -> None:
    """Hand calculation, a leg leaning 41 deg (foot ahead) with 1,200 N in its spring: the hip adds
    ``tau / l`` across the leg, so the torque that leans the ground force ``traction_margin_rad`` inside the
    cone is ``F l tan(41 deg - atan(mu) + margin)``, positive (forward at the foot) for a foot ahead, and the
    hip gives it in the compression; in the rebound, for a foot behind the hip and for a leg inside the cone
    it gives at most the attitude law's friction-limited torque."""
    from slip_env import controller as law

    env = gym.make("SlipHopper-v0", traction_margin_rad=0.2)
    env.reset(seed=0)
    sim = env.unwrapped.sim
    params, state, views = sim.controller_params[0], sim.controller_state[0], sim._views
    stiffness, compression = 40_000.0, 0.03
    state["stiffness_n_per_m"], state["thrust_on"] = stiffness, False
    views.qpos[params["qpos_leg"]] = compression
    views.qpos[params["qpos_pitch"]] = 0.0
    lever = params["leg_rest_length_m"] - compression
    views.qpos[params["qpos_hip"]] = math.radians(-41.0)
    law.update(params, state, views, law.COMPRESSION, 0.0)
    expected = stiffness * compression * lever * math.tan(math.radians(41.0) - math.atan(0.75) + 0.2)
    assert views.ctrl[params["hip_actuator"]] == pytest.approx(expected, rel=1e-12)
    # The same leg at push-off, and a foot that lands behind the hip, are the attitude law's: a leg beyond
    # the cone gets its friction limit, zero; the law itself turns the force of a foot behind the other way.
    law.update(params, state, views, law.REBOUND, 0.0)
    assert views.ctrl[params["hip_actuator"]] == 0.0
    views.qpos[params["qpos_hip"]] = math.radians(41.0)
    law.update(params, state, views, law.COMPRESSION, 0.0)
    assert views.ctrl[params["hip_actuator"]] == 0.0
    assert law.traction_torque_n_m(params, state, views, math.radians(41.0)) == pytest.approx(-expected, rel=1e-12)
    views.qpos[params["qpos_hip"]] = math.radians(-36.0)
    law.update(params, state, views, law.COMPRESSION, 0.0)
    inside_limit = 0.8 * math.tan(math.atan(0.75) - math.radians(36.0)) * stiffness * compression * lever
    assert abs(views.ctrl[params["hip_actuator"]]) <= inside_limit * (1 + 1e-12)


def test_the_sighted_reference_lands_on_time_where_the_blind_landing_does_not() -> None:
    """``ground_preview``: each landing planned on its true floor. On the same scripted steps of 4 cm up and
    down at 9 m/s the sighted touchdowns come within the flat floor's 0.5 ms of the planned instant (the
    contact precedes the centre-of-mass prediction by 0.2-0.45 ms there); the blind ones miss by the time a
    4 cm step takes at the descent's ~1.9 m/s, about 20 ms, and the policy's observation is the same."""
    ground = [0.0, 0.04, 0.0, -0.04, 0.0, 0.04]
    blind = _run("tmm", 9.0, 6, ground=ground)
    sighted = _run("tmm", 9.0, 6, ground=ground, ground_preview=True)
    assert len(blind) == len(sighted) == 6
    assert all(abs(info["touchdown_timing_error_s"]) < 5e-4 for info in sighted)
    blind_errors = [abs(info["touchdown_timing_error_s"]) for info in blind[1:4]]
    assert min(blind_errors) > 1e-2
    assert blind[0]["touchdown_timing_error_s"] == sighted[0]["touchdown_timing_error_s"]


def test_the_sighted_reference_is_off_by_default_and_a_flag() -> None:
    env = gym.make("SlipHopper-v0")
    assert env.unwrapped.config.controller.ground_preview is False
    with pytest.raises(ValueError, match="ground_preview"):
        gym.make("SlipHopper-v0", ground_preview=1.0)
