"""The compiled hop loop against MuJoCo's own bookkeeping (slip_env.hop_kernel).

The kernel keeps its own clock (``d.time`` is a struct field it cannot read), reads contact from the
foot's contact sensor (``d.ncon`` likewise) and stops for video frames and timestep changes; each is
checked here against what MuJoCo itself reports, and a hop interrupted for frames against the same hop
run straight through.
"""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from baselines.registry import make_policy
from slip_env.hopper import SlipHopperEnv
from slip_env.profiles import ConstantProfile

pytestmark = pytest.mark.slow  # physics runs


def _tmm_hops(env: SlipHopperEnv, hops: int, speed_m_per_s: float = 5.0) -> list[tuple]:
    policy = make_policy("tmm", env)
    options = {"speed_profile": ConstantProfile(speed_m_per_s), "initial_speed": speed_m_per_s}
    obs, _ = env.reset(seed=3, options=options)
    rows = []
    for _ in range(hops):
        action, _ = policy.predict(obs, deterministic=True)
        obs, reward, terminated, _, info = env.step(action)
        assert not terminated, info["termination"]
        kernel_clock = float(env.sim.hop_state[0]["time_s"])
        rows.append((tuple(obs.tolist()), reward, info["stance_time"], env.sim.physics_steps, kernel_clock))
    return rows


def test_the_kernel_clock_is_mujocos() -> None:
    env = SlipHopperEnv()
    policy = make_policy("tmm", env)
    obs, _ = env.reset(seed=0, options={"speed_profile": ConstantProfile(9.0), "initial_speed": 9.0})
    for _ in range(5):
        action, _ = policy.predict(obs, deterministic=True)
        obs, *_ = env.step(action)
        assert float(env.sim.hop_state[0]["time_s"]) == float(env.data.time)  # bit for bit
        assert float(env.model.opt.timestep) == float(env.sim.hop_state[0]["current_timestep_s"])


def test_the_foot_contact_sensor_counts_what_ncon_counts() -> None:
    env = SlipHopperEnv()
    env.reset(seed=0, options={"target_speed": 3.0, "initial_speed": 3.0})
    model, data, sensor = env.model, env.data, env.sim.ids.foot_contact_sensor
    model.opt.timestep = env.sim.stance_timestep_s
    in_contact = []
    for _ in range(30_000):  # a passive drop from the apex: falls, lands, bounces, slides
        mujoco.mj_step(model, data)
        assert (data.sensordata[sensor] > 0) == (data.ncon > 0), f"t = {data.time}"
        in_contact.append(data.ncon > 0)
    assert any(in_contact) and not all(in_contact)


def test_a_hop_stopped_for_video_frames_is_the_hop_run_straight_through() -> None:
    straight = _tmm_hops(SlipHopperEnv(), 4)
    filmed_env = SlipHopperEnv(render_mode="rgb_array_list", render_width=64, render_height=48)
    filmed = _tmm_hops(filmed_env, 4)
    frames = filmed_env.render()
    assert filmed == straight  # bit for bit, however often the loop stopped for a frame
    simulated_s = float(filmed_env.data.time)
    assert len(frames) == 1 + int(np.floor(simulated_s * filmed_env.metadata["render_fps"]))
    filmed_env.close()


@pytest.mark.parametrize("blow_up", ["warning", "non_finite"])
def test_an_apex_reached_in_a_blown_up_state_ends_the_hop_as_unstable(blow_up: str) -> None:
    """The slow checks run once a control period; a state that blew up after the last one and reaches the apex
    in the same advance is reported ``unstable``, not handed back as an apex (found by benchmarks/fuzz_env.py)."""
    from slip_env import hop_kernel
    from slip_env.controller import ASCENT
    from slip_env.hop_record import TERMINATION_NAMES
    from slip_env.hop_state import HopCommand, start_hop

    env = SlipHopperEnv()
    env.reset(seed=0, options={"target_speed": 3.0})
    sim = env.sim
    record = sim.hop_state[0]
    start_hop(sim.hop_state, HopCommand(2e4, 0.3, 0.0), time_s=float(sim.data.time),
              timestep_s=float(sim.model.opt.timestep))
    record["phase"], record["pending_steps"], record["period_due"] = ASCENT, 0, False
    sim.data.qvel[sim.ids.dof_z] = -1e-3  # the apex, at once
    if blow_up == "warning":
        sim.data.warning[mujoco.mjtWarning.mjWARN_BADQVEL].number = 1
    else:
        sim.data.qvel[sim.ids.dof_pitch] = np.inf
    over = hop_kernel.flight_advance(sim.workspace)
    assert over and TERMINATION_NAMES[int(record["termination"])] == "unstable"
    # The same apex in a sound state is an apex.
    sim.data.warning[mujoco.mjtWarning.mjWARN_BADQVEL].number = 0
    sim.data.qvel[sim.ids.dof_pitch] = 0.0
    start_hop(sim.hop_state, HopCommand(2e4, 0.3, 0.0), time_s=float(sim.data.time),
              timestep_s=float(sim.model.opt.timestep))
    record["phase"], record["pending_steps"], record["period_due"] = ASCENT, 0, False
    assert hop_kernel.flight_advance(sim.workspace)
    assert int(record["termination"]) == 0
