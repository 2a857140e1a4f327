"""What the generalist's mass input does at one speed: the settled speed RMSE of TMM, of the generalist, and
of the generalist shown a sprung mass other than the robot's (TMM still plans for the true robot).

    MUJOCO_GL=egl python benchmarks/generalist_mass_input.py [--model ZIP] [--speed 1.0]

Each cell is one constant-speed episode from seed 0, 20 hops, settled RMSE over hops 6-20, as a
``slip-bench sweep`` cell is; robots are the 0.6 m leg at 60 and 75 kg body mass (the sweep's cells where
every trained generalist settles further from the target than TMM + 0.02 m/s). Why: it tells a residual
that has not resolved the mass dimension at low speed from a physical need of heavy robots
(``docs/design.md``, "The generalist's speed reward"). ``--model`` is a zip you name (it is unpickled);
without it, the shipped generalist, checked by its SHA-256.
"""

from __future__ import annotations

import argparse
import dataclasses

import gymnasium as gym

import slip_env  # noqa: F401  (registers SlipHopper-v0)
from agents.residual_policy import ResidualPolicy
from baselines.registry import make_policy
from evaluation.shared.episode import run_episode
from evaluation.shared.metrics import speed_rmse_settled
from slip_env.config import load_hopper_config
from slip_env.profiles import ConstantProfile
from slip_env.robot_family import SIMILAR_LEG_LENGTHS, similar_robot_overrides
from slip_model.params import RobotConfig

HOPS = 20
SETTLE_HOPS = 6
ROBOTS = ((0.6, 60.0), (0.6, 75.0))  # (leg rest length m, body mass kg)
SHOWN_SPRUNG_MASSES_KG = (20.0, 35.0, 50.0)


class ShownMassPolicy(ResidualPolicy):
    """``policy`` whose residual is shown ``sprung_mass_kg`` instead of the robot's; TMM plans for the robot."""

    def __init__(self, policy: ResidualPolicy, sprung_mass_kg: float) -> None:
        super().__init__(policy.model, policy.config, policy.tmm, policy.normalize_observation)
        self.sprung_mass_kg = sprung_mass_kg

    def observed_robot(self) -> RobotConfig:
        return dataclasses.replace(self.tmm.robot, mass_kg=self.sprung_mass_kg)


def settled_rmse(env: gym.Env, policy, speed_m_per_s: float) -> tuple[float, bool]:
    """Settled speed RMSE (m/s) of one sweep-like cell and whether it fell."""
    columns, termination = run_episode(env, policy, ConstantProfile(speed_m_per_s, HOPS), seed=0)
    rmse = speed_rmse_settled(columns["forward_speed"], columns["target_speed"], SETTLE_HOPS)
    return rmse, termination is not None


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--model", default=None, help="generalist zip you name (default: the shipped one)")
    parser.add_argument("--speed", type=float, default=1.0, help="target speed (m/s)")
    args = parser.parse_args(argv)
    for leg, mass in ROBOTS:
        env = gym.make("SlipHopper-v0", **similar_robot_overrides(load_hopper_config(), leg, mass, SIMILAR_LEG_LENGTHS))
        generalist = make_policy("ppo-generalist", env, model_path=args.model)
        cells = [("tmm", generalist.tmm), ("generalist", generalist)]
        cells += [(f"told {m:.0f} kg", ShownMassPolicy(generalist, m)) for m in SHOWN_SPRUNG_MASSES_KG]
        figures = []
        for label, policy in cells:
            rmse, fell = settled_rmse(env, policy, args.speed)
            figures.append(f"{label} {rmse:.3f}{' FELL' if fell else ''}")
        print(f"{leg} m / {mass:.0f} kg (sprung {generalist.tmm.robot.mass_kg:.1f} kg) at {args.speed} m/s, "
              f"settled RMSE (m/s): " + "; ".join(figures))
        env.close()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
