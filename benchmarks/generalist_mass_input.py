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
import numpy as np

import slip_env  # noqa: F401  (registers SlipHopper-v0)
from agents.residual import residual_observation, residual_to_action
from baselines.registry import make_policy
from slip_env.config import load_hopper_config
from slip_env.robot_family import SIMILAR_LEG_LENGTHS, similar_robot_overrides

HOPS = 20
SETTLE_HOPS = 6
ROBOTS = ((0.6, 60.0), (0.6, 75.0))  # (leg rest length m, body mass kg)
SHOWN_SPRUNG_MASSES_KG = (20.0, 35.0, 50.0)


def settled_rmse(env: gym.Env, policy, speed_m_per_s: float, shown_sprung_mass_kg: float | None,
                 use_residual: bool) -> tuple[float, bool]:
    """Settled speed RMSE (m/s) of one episode and whether it fell; ``shown_sprung_mass_kg`` replaces the
    robot's mass in the residual's observation only."""
    observation, _ = env.reset(seed=0, options={"target_speed": speed_m_per_s})
    policy.reset()
    shown = policy.tmm.robot if shown_sprung_mass_kg is None else dataclasses.replace(
        policy.tmm.robot, mass_kg=shown_sprung_mass_kg)
    speeds, fell = [], False
    for _ in range(HOPS):
        tmm_action = policy.tmm.act(observation)
        action = tmm_action
        if use_residual:
            features = residual_observation(observation, tmm_action, True, shown,
                                            policy.config.speed_error_scale_m_per_s)
            residual, _ = policy.model.predict(features, deterministic=True)
            action = residual_to_action(np.asarray(residual).reshape(2), tmm_action, policy.config)
        observation, _, fell, _, info = env.step(np.asarray(action, dtype=np.float32))
        speeds.append(info["forward_speed"])
        if fell:
            break
    errors = np.array(speeds[SETTLE_HOPS:]) - speed_m_per_s
    return float(np.sqrt(np.mean(errors**2))) if errors.size else float("nan"), bool(fell)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--model", default=None, help="generalist zip you name (default: the shipped one)")
    parser.add_argument("--speed", type=float, default=1.0, help="target speed (m/s)")
    args = parser.parse_args(argv)
    for leg, mass in ROBOTS:
        env = gym.make("SlipHopper-v0", **similar_robot_overrides(load_hopper_config(), leg, mass, SIMILAR_LEG_LENGTHS))
        policy = make_policy("ppo-generalist", env, model_path=args.model)
        cells = [("tmm", None, False), ("generalist", None, True)]
        cells += [(f"told {m:.0f} kg", m, True) for m in SHOWN_SPRUNG_MASSES_KG]
        figures = []
        for label, shown, use_residual in cells:
            rmse, fell = settled_rmse(env, policy, args.speed, shown, use_residual)
            figures.append(f"{label} {rmse:.3f}{' FELL' if fell else ''}")
        print(f"{leg} m / {mass:.0f} kg (sprung {policy.tmm.robot.mass_kg:.1f} kg) at {args.speed} m/s, "
              f"settled RMSE (m/s): " + "; ".join(figures))
        env.close()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
