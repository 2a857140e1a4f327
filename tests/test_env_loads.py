"""The hop's loads and work (``slip_env.hop_loads``) against hand arithmetic and MuJoCo's own bookkeeping.

References, none of them the compiled loop's accumulation: the momentum balance (gravity over the hop's
duration, the apex speed change), MuJoCo's total momentum (``mj_subtreeVel``) and energy (``mj_energyPos``
+ ``mj_energyVel``) at the apexes, computed here on a copy of the data, and a step-by-step trace of
MuJoCo's contact forces (``mj_contactForce``) read from Python between the physics steps.
"""

from __future__ import annotations

import copy
import math

import mujoco
import numpy as np
import pytest
from falling import step_until_it_falls
from frame_probes import EveryPeriod

from baselines.registry import make_policy
from slip_env.hop_state import HopCommand
from slip_env.hopper import SlipHopperEnv
from slip_env.profiles import make_profile

GRAVITY_M_PER_S2 = 9.81
#: configs/hopper.yaml: a 30 kg body and a leg of 30 / 20 kg.
TOTAL_MASS_KG = 30.0 + 30.0 / 20.0
WEIGHT_N = TOTAL_MASS_KG * GRAVITY_M_PER_S2
LEG_REST_LENGTH_M = 0.6
LOAD_KEYS = ("peak_vertical_grf_n", "peak_grf_body_weights", "touchdown_impact_n", "peak_horizontal_grf_n",
             "mean_vertical_grf_n", "vertical_impulse_n_s", "horizontal_impulse_n_s")
WORK_KEYS = ("leg_positive_work_j", "leg_negative_work_j", "hip_positive_work_j", "hip_negative_work_j",
             "damping_work_j", "cost_of_transport", "hop_duration_s", "hop_distance_m")


def apex_energy_and_momentum(env: SlipHopperEnv) -> tuple[float, np.ndarray]:
    """MuJoCo's mechanical energy less the leg spring's potential (J), and the total linear momentum (N s,
    x y z), at the env's current apex, on a copy of its data (the env's own data stays untouched)."""
    sim = env.sim
    model, data = sim.model, copy.copy(sim.data)
    mujoco.mj_forward(model, data)
    mujoco.mj_energyPos(model, data)
    mujoco.mj_energyVel(model, data)
    mujoco.mj_subtreeVel(model, data)
    leg = sim.ids.qpos_leg
    spring_j = 0.5 * model.jnt_stiffness[sim.ids.leg_joint] * (data.qpos[leg] - model.qpos_spring[leg]) ** 2
    return float(data.energy[0] - spring_j + data.energy[1]), TOTAL_MASS_KG * data.subtree_linvel[0].copy()


def profile_hops(profile: str, seed: int = 0) -> list[dict]:
    """TMM along ``profile`` from ``reset(seed)``: per hop its info, the apex speed and time before it, and
    the change of MuJoCo's energy and momentum over it."""
    env = SlipHopperEnv()
    policy = make_policy("tmm", env)
    observation, info = env.reset(seed=seed, options={"speed_profile": make_profile(profile)})
    assert mujoco.mj_getTotalmass(env.sim.model) == pytest.approx(TOTAL_MASS_KG, rel=1e-12)
    energy, momentum = apex_energy_and_momentum(env)
    time_s, speed, x = float(env.sim.data.time), float(env.sim.data.qvel[env.sim.ids.dof_x]), 0.0
    x = float(env.sim.data.qpos[env.sim.ids.qpos_x])
    hops = []
    while True:
        action, _ = policy.predict(observation, deterministic=True)
        observation, _, terminated, truncated, info = env.step(action)
        if terminated:
            hops.append({"info": info, "terminated": True})
            break
        new_energy, new_momentum = apex_energy_and_momentum(env)
        hops.append({"info": info, "terminated": False, "duration_s": info["time"] - time_s,
                     "speed_change": info["forward_speed"] - speed, "distance_m": info["x_position"] - x,
                     "energy_change_j": new_energy - energy, "momentum_change": new_momentum - momentum})
        energy, momentum = new_energy, new_momentum
        time_s, speed, x = info["time"], info["forward_speed"], info["x_position"]
        if truncated:
            break
    env.close()
    return hops


@pytest.fixture(scope="module", params=["paper", "ultra", "braking"])
def hops(request: pytest.FixtureRequest) -> list[dict]:
    return profile_hops(request.param)


def test_the_profiles_run_to_their_end(hops: list[dict]) -> None:
    assert not any(h["terminated"] for h in hops)
    assert len(hops) >= 160


def test_vertical_impulse_carries_the_weight_over_the_hop(hops: list[dict]) -> None:
    """Apex to apex the vertical momentum is unchanged, so the floor's impulse is m g T_hop (1 %), and the
    mean stance force is m g T_hop / T_stance, the paper's relation (1 %)."""
    for hop in hops:
        info, weight_impulse = hop["info"], WEIGHT_N * hop["duration_s"]
        assert info["hop_duration_s"] == pytest.approx(hop["duration_s"], abs=1e-9)
        assert info["vertical_impulse_n_s"] == pytest.approx(weight_impulse, rel=0.01)
        assert info["mean_vertical_grf_n"] == pytest.approx(
            WEIGHT_N * hop["duration_s"] / info["stance_time"], rel=0.01)
        # MuJoCo's own total momentum closes it tighter (the apex is the body's, not the leg's).
        exact = hop["momentum_change"][2] + weight_impulse
        assert info["vertical_impulse_n_s"] == pytest.approx(exact, rel=2e-3)


def test_horizontal_impulse_is_the_speed_change(hops: list[dict]) -> None:
    """The floor's horizontal impulse is m x the apex speed change; within 1 % of the hop's impulse m g T_hop
    (a steady hop's speed change is near zero, so a relative 1 % of it would ask for round-off)."""
    for hop in hops:
        info, scale = hop["info"], WEIGHT_N * hop["duration_s"]
        assert info["horizontal_impulse_n_s"] == pytest.approx(TOTAL_MASS_KG * hop["speed_change"], abs=0.01 * scale)
        assert info["horizontal_impulse_n_s"] == pytest.approx(hop["momentum_change"][0], abs=2e-3 * scale)


def test_work_closes_the_energy_balance(hops: list[dict]) -> None:
    """Apex to apex, the change of MuJoCo's energy (gravity + kinetic; the leg spring's work is in the leg's
    terms) is the actuators' and the damping's work, less what the soft contact and the integrator
    dissipate: never a gain, at most 0.5 % of the hop's positive work (0.07-0.18 % measured)."""
    residuals = []
    for hop in hops:
        info = hop["info"]
        work = (info["leg_positive_work_j"] + info["leg_negative_work_j"] + info["hip_positive_work_j"]
                + info["hip_negative_work_j"] + info["damping_work_j"])
        residual = hop["energy_change_j"] - work
        positive = info["leg_positive_work_j"] + info["hip_positive_work_j"]
        assert -0.005 * positive <= residual <= 1e-3, (info["hop"], residual, positive)
        residuals.append(residual)
    assert np.median(residuals) < 0.0  # the contact dissipates


def test_work_and_cost_of_transport_by_hand(hops: list[dict]) -> None:
    for hop in hops:
        info = hop["info"]
        assert info["leg_positive_work_j"] > 0.0 and info["hip_positive_work_j"] >= 0.0
        assert info["leg_negative_work_j"] < 0.0 and info["hip_negative_work_j"] <= 0.0
        assert info["damping_work_j"] < 0.0
        assert info["hop_distance_m"] == pytest.approx(hop["distance_m"], abs=1e-9)
        cost = (info["leg_positive_work_j"] + info["hip_positive_work_j"]) / (WEIGHT_N * hop["distance_m"])
        assert info["cost_of_transport"] == pytest.approx(cost, rel=1e-9)
        assert info["peak_grf_body_weights"] == pytest.approx(info["peak_vertical_grf_n"] / WEIGHT_N, rel=1e-9)
        assert info["mean_vertical_grf_n"] < info["peak_vertical_grf_n"]


def test_stance_forces_match_a_step_by_step_trace_of_mujocos_contact_forces() -> None:
    """One hop stepped by the compiled loop with a callback after every physics step: the floor's force on
    the foot from ``mj_contactForce`` (rotated to the world frame) gives the impulses, the landing transient's
    peak (the first 10 contact time constants from the first contact) and the active peaks."""
    env = SlipHopperEnv()
    env.reset(seed=3, options={"target_speed": 6.0, "initial_speed": 6.0})
    sim = env.sim
    model, data = sim.model, sim.data
    trace = []

    def after_step() -> None:
        force = np.zeros(3)
        for i in range(data.ncon):
            local = np.zeros(6)
            mujoco.mj_contactForce(model, data, i, local)
            world = data.contact[i].frame.reshape(3, 3).T @ local[:3]  # on geom2, from geom1
            force += world if data.contact[i].geom2 == sim.ids.foot_geom else -world
        trace.append((float(data.time), float(model.opt.timestep), force))

    window_s = 10 * env.config.hopper.contact_timeconst_s
    hop = sim.run_hop(HopCommand(2.2e4, math.radians(18.0), 0.0), EveryPeriod(-math.inf, 0.0, after_step))
    assert hop.termination is None
    # A frame is due after every advance (its clock never moves on): one step each in stance and at the
    # floor, where the foot touches it (the flight's advances of several steps are all without contact).
    ends = np.array([t for t, _, _ in trace])
    steps = np.array([dt for _, dt, _ in trace])
    forces = np.array([f for _, _, f in trace])
    starts = ends - steps
    advanced = np.diff(ends, prepend=ends[0] - steps[0])
    touching = forces[:, 2] > 0.0
    assert np.allclose(advanced[touching], steps[touching], rtol=1e-6)
    assert not touching[0] and not touching[-1]
    first = starts[touching][0]
    transient = touching & (starts - first < window_s)
    after = touching & ~transient
    assert hop.vertical_impulse_n_s == pytest.approx(float(np.sum(forces[:, 2] * steps)), rel=1e-9)
    assert hop.horizontal_impulse_n_s == pytest.approx(float(np.sum(forces[:, 0] * steps)), rel=1e-9, abs=1e-9)
    assert hop.touchdown_impact_n == pytest.approx(float(forces[transient, 2].max()), rel=1e-9)
    assert hop.peak_vertical_grf_n == pytest.approx(float(forces[after, 2].max()), rel=1e-9)
    assert hop.peak_horizontal_grf_n == pytest.approx(float(np.abs(forces[after, 0]).max()), rel=1e-9)
    # The transient is the foot's collision: far above the spring's force at that compression.
    assert hop.touchdown_impact_n > 2.0 * float(forces[transient, 2][-1])


def test_a_terminating_hop_reports_nan_loads() -> None:
    """A hop that ends the episode before its liftoff has no stance loads; one that ends before the apex has
    no work or cost of transport (NaN, as the docstring says)."""
    _, info = step_until_it_falls(SlipHopperEnv())
    for key in WORK_KEYS:
        assert math.isnan(info[key]), key
    if math.isnan(info["stance_time"]):
        for key in LOAD_KEYS:
            assert math.isnan(info[key]), key


def test_energy_cost_reward_term() -> None:
    """``reward_energy = -w (leg + hip positive work) / (m g L0)`` on a hop that did not terminate, and the
    reward is the sum of its terms; the default weight 0 leaves the hops and the other terms as they were."""
    weighted, default = SlipHopperEnv(energy_cost_weight=0.5), SlipHopperEnv()
    action = np.array([2.2e4, math.radians(18.0)], dtype=np.float32)
    for env in (weighted, default):
        env.reset(seed=1, options={"target_speed": 4.0})
    for _ in range(4):
        _, reward, terminated, _, info = weighted.step(action)
        _, default_reward, _, _, default_info = default.step(action)
        assert not terminated
        positive = info["leg_positive_work_j"] + info["hip_positive_work_j"]
        assert info["reward_energy"] == pytest.approx(-0.5 * positive / (WEIGHT_N * LEG_REST_LENGTH_M), rel=1e-12)
        assert info["reward_energy"] < -0.01
        terms = [value for key, value in info.items() if key.startswith("reward_")]
        assert len(terms) == 6 and reward == pytest.approx(sum(terms), rel=1e-12)
        assert default_info["reward_energy"] == 0.0
        assert default_reward == pytest.approx(reward - info["reward_energy"], rel=1e-12)
        assert default_info["forward_speed"] == info["forward_speed"]


def test_body_weights_follow_the_model_s_masses() -> None:
    """A model whose masses were rescaled after it was built (as ``training.randomize_mass_fraction`` does) is
    measured in its own body weights, and its energy term in its own ``m g L0``."""
    env = SlipHopperEnv(energy_cost_weight=1.0)
    env.sim.model.body_mass[:] *= 1.2
    env.reset(seed=1, options={"target_speed": 4.0})
    _, _, terminated, _, info = env.step(np.array([2.6e4, math.radians(18.0)], dtype=np.float32))
    assert not terminated
    weight = 1.2 * WEIGHT_N
    assert info["peak_grf_body_weights"] == pytest.approx(info["peak_vertical_grf_n"] / weight, rel=1e-12)
    positive = info["leg_positive_work_j"] + info["hip_positive_work_j"]
    assert info["reward_energy"] == pytest.approx(-positive / (weight * LEG_REST_LENGTH_M), rel=1e-12)
