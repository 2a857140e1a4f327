"""The MuJoCo hopper is a SLIP: a passive stance matches the exact integrator of baselines.stance.

With the leg mass negligible, damping and thrust off and the pitch held (hip at the centre of mass,
massless leg: no pitch torque), a stance started from a touchdown state must reproduce the exact
model's stance time within 2 % and liftoff angle within 1 degree. The stiffness of each case is the
exact solver's own symmetric-stance stiffness (K_sym), so every case is a genuine forward stance.
"""

import math

import pytest

from baselines.stance import numerical_stiffness, simulate_stance
from slip_env.physics_check import mujoco_stance

MASS_KG = 30.0
LEG_M = 0.6
VY0 = -1.0

CASES = [(1.0, 15.0), (3.0, 20.0), (3.0, 30.0), (6.0, 15.0), (6.0, 30.0), (10.0, 25.0), (10.0, 30.0)]


@pytest.mark.parametrize(("speed", "angle_deg"), CASES)
def test_mujoco_stance_matches_exact_slip(speed: float, angle_deg: float) -> None:
    theta0 = math.radians(angle_deg)
    stiffness = numerical_stiffness(MASS_KG, LEG_M, theta0, speed, VY0, criterion="symmetric").stiffness
    exact = simulate_stance(MASS_KG, LEG_M, stiffness, theta0, speed, VY0)
    sim = mujoco_stance(MASS_KG, LEG_M, stiffness, theta0, speed, VY0)
    assert exact.outcome == "liftoff"
    assert sim.outcome == "liftoff"
    assert sim.stance_time == pytest.approx(exact.stance_time, rel=0.02)
    assert abs(math.degrees(sim.liftoff_angle - exact.liftoff_angle)) < 1.0
    assert sim.max_compression == pytest.approx(exact.max_compression, rel=0.05)
    assert sim.max_pitch < 1e-6
