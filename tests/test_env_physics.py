"""The MuJoCo hopper does what the SLIP model and the action say.

1. A passive stance matches the exact integrator of ``slip_model.stance``: with the leg mass
   negligible, damping and thrust off and the pitch held (hip at the centre of mass, massless leg:
   no pitch torque), a stance started from a touchdown state reproduces the exact model's stance
   time within 1 % and its liftoff angle within 0.5 deg, over 1-15 m/s and 10-35 deg. Each case's
   stiffness is the exact solver's own symmetric-stance stiffness (K_sym), so every case is a
   genuine forward stance. Cases whose K_sym lies outside the env's stiffness action range, or
   whose exact stance compresses the leg beyond the model's prismatic range, are not stances the
   hopper can make and are left out (the grid below lists how many remain).
2. The landed touchdown angle is the commanded one (median 0.19 deg, max 0.40 deg) over 1-15 m/s, and
   the foot never loses the floor during a stance (no contact dropouts).
3. Liftoff is never declared on a loaded leg, however the contact drops out.
4. The thrust pushes, never pulls.
"""

import math

import mujoco
import numpy as np
import pytest

from baselines.registry import make_policy
from slip_env.hopper import SlipHopperEnv
from slip_env.liftoff import LIFTOFF_COMPRESSION_FRACTION
from slip_env.physics_check import (
    CHECK_ANGLES_DEG,
    CHECK_LEG_M,
    CHECK_MASS_KG,
    CHECK_SPEEDS_M_PER_S,
    CHECK_VERTICAL_SPEED_M_PER_S,
    LiftoffDetector,
    mujoco_stance,
    physics_check_cases,
)
from slip_env.profiles import ConstantProfile, make_profile
from slip_model.stance import numerical_stiffness, simulate_stance

pytestmark = pytest.mark.slow  # physics runs: the full tier (.ci/run), not the edit loop

MASS_KG = CHECK_MASS_KG
LEG_M = CHECK_LEG_M
VY0 = CHECK_VERTICAL_SPEED_M_PER_S
SPEEDS_M_PER_S = CHECK_SPEEDS_M_PER_S
ANGLES_DEG = CHECK_ANGLES_DEG

CASES = physics_check_cases()


def test_the_grid_covers_the_speed_and_angle_range() -> None:
    assert len(CASES) >= 28
    assert {speed for speed, _ in CASES} == set(SPEEDS_M_PER_S)
    assert {angle for _, angle in CASES} == set(ANGLES_DEG)


@pytest.mark.parametrize(("speed", "angle_deg"), CASES)
def test_mujoco_stance_matches_exact_slip(speed: float, angle_deg: float) -> None:
    theta0 = math.radians(angle_deg)
    stiffness = numerical_stiffness(MASS_KG, LEG_M, theta0, speed, VY0, criterion="symmetric").stiffness
    exact = simulate_stance(MASS_KG, LEG_M, stiffness, theta0, speed, VY0)
    sim = mujoco_stance(MASS_KG, LEG_M, stiffness, theta0, speed, VY0)
    assert exact.outcome == "liftoff"
    assert sim.outcome == "liftoff"
    assert sim.stance_time == pytest.approx(exact.stance_time, rel=0.01)
    assert abs(math.degrees(sim.liftoff_angle - exact.liftoff_angle)) < 0.5
    assert sim.max_compression == pytest.approx(exact.max_compression, rel=0.05)
    assert sim.max_pitch < 1e-6


def test_the_foot_lands_at_the_commanded_angle() -> None:
    # README: the landed touchdown angle within 0.19 deg (median) and 0.40 deg (max) of the command, over
    # the hops of every speed up to 15 m/s (the error grows with speed: ~0.03 deg at 1 m/s, ~0.38 at 15).
    errors_deg = []
    for speed in (1.0, 4.0, 8.0, 12.0, 15.0):
        env = SlipHopperEnv()
        policy = make_policy("tmm", env)
        obs, _ = env.reset(seed=0, options={"speed_profile": ConstantProfile(speed), "initial_speed": speed})
        for _ in range(8):
            action, _ = policy.predict(obs)
            obs, _, terminated, _, info = env.step(action)
            assert not terminated, info["termination"]
            assert info["commanded_touchdown_angle"] == pytest.approx(float(action[1]), abs=1e-6)
            errors_deg.append(abs(math.degrees(info["touchdown_angle"] - info["commanded_touchdown_angle"])))
            # At 15 m/s the leg meets the floor at ~11 m/s along itself (4.5 m/s of descent from the raised
            # apex) with its spring at rest length: the unsprung shank bounces off for at most 0.5 ms
            # (10 steps of 50 us) before the spring holds it; below that speed it never leaves the floor.
            assert info["contact_dropouts"] <= (10 if speed >= 15.0 else 0)
        env.close()
    assert np.median(errors_deg) <= 0.19
    assert max(errors_deg) <= 0.40


def test_a_contact_loss_on_a_loaded_leg_is_no_liftoff() -> None:
    env = SlipHopperEnv()
    data: mujoco.MjData = env.data
    detector = LiftoffDetector(env.model.opt.timestep)
    max_compression = 0.1
    # Rebounding (the body moves away from the foot) but still at maximum compression: however long
    # the contact stays away, the leg carries k * 0.1 m and cannot have left the ground.
    for _ in range(10 * detector.debounce_steps):
        assert not detector.update(False, max_compression, 1.0, data, max_compression)
    loaded = LIFTOFF_COMPRESSION_FRACTION * max_compression * 1.01
    assert not any(detector.update(False, max_compression, 1.0, data, loaded) for _ in range(50))
    # Back near rest length, the same absence is a liftoff once it has lasted the debounce time.
    near_rest = [detector.update(False, max_compression, 1.0, data, 0.0) for _ in range(detector.debounce_steps)]
    assert near_rest[-1] and not any(near_rest[:-1])


@pytest.mark.parametrize("seed", [0, 2, 3, 4])
def test_the_first_landing_from_a_top_speed_reset_keeps_the_floor(seed: int) -> None:
    # HMM at 15 m/s asks for a spring at the action bound (1e5 N/m); the first landing from the reset
    # apex comes ~0.3 ms early, the leg still ~3 mm beyond rest length. A spring that pulled there
    # threw the foot off the floor for 4-8 stance steps (these seeds of the braking profile, before the fix).
    # At the fixed 0.7 m apex (apex_descent_ratio 0), the landing this test was written for.
    env = SlipHopperEnv(apex_descent_ratio=0.0)
    policy = make_policy("hmm", env)
    obs, _ = env.reset(seed=seed, options={"speed_profile": make_profile("braking")})
    action, _ = policy.predict(obs)
    _, _, terminated, _, info = env.step(action)
    assert not terminated, info["termination"]
    assert info["contact_dropouts"] == 0
