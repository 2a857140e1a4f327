"""``predictive-sampling``: an oracle that tries candidate actions on the env itself and keeps the best.

At each apex :class:`PredictiveSamplingPolicy` snapshots the env it drives (``env.unwrapped.get_state()``),
steps each candidate action for a horizon of ``horizon_hops`` hops (the candidate held), scores it by the
env's own reward summed over the horizon, restores the snapshot after each candidate and returns the best
(the first of equals; the candidates are a fixed grid, so it is deterministic). This is MuJoCo MPC's
predictive sampling on the true simulator, with the disturbances of the coming hops included.

**It is a ceiling, not a controller.** It measures what a greedy policy over one hop (or ``H`` hops) could
do with a perfect model of the robot and of its world, the coming ground and pushes included; a robot
cannot run it. Why it exists: it gives the RL and analytic policies a reference for how much of the
per-hop reward is left to earn.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from baselines.policies import ClosedFormPolicy, PolicyConfig
from baselines.protocol import Decision, Policy, env_robot_and_strategy, require_si_actions
from slip_env.display import IN_HOP_RENDER_MODES

#: The candidate sets: the residual's reach around TMM's action, or the whole SI action space.
ACTION_SETS: tuple[str, ...] = ("around-tmm", "full")
#: ``around-tmm``: TMM's stiffness times ``1 + u``, ``u`` in [-this, +this] ...
STIFFNESS_REACH = 0.3
#: ... and TMM's touchdown angle plus ``d``, ``d`` in [-this, +this] degrees.
ANGLE_REACH_DEG = 3.0
#: Grid points per action axis by default: 5 x 5 around TMM, 7 x 7 over the whole space.
DEFAULT_GRID_POINTS: dict[str, int] = {"around-tmm": 5, "full": 7}


class PredictiveSamplingPolicy(Policy):
    """The best of a grid of candidate actions by the env's own reward over ``horizon_hops`` hops.

    Args:
        env: the env it drives (SI actions); it must be the env whose observations :meth:`act` gets, since
            the candidates are stepped on ``env.unwrapped`` (snapshot, step, restore).
        action_set: ``"around-tmm"``: TMM's action (:class:`baselines.policies.ClosedFormPolicy`, on the
            same ``gains``) with stiffness x ``1 + u``, ``u`` on ``grid_points`` points of [-0.3, 0.3], and
            touchdown angle + ``d``, ``d`` on ``grid_points`` points of [-3, 3] deg; TMM's own action is
            the first candidate (so a tie keeps it). ``"full"``: stiffness on ``grid_points``
            log-spaced points of the SI bounds x angle on ``grid_points`` evenly spaced points.
        horizon_hops: hops each candidate is held for (>= 1); the score is the sum of their rewards, up
            to a hop that ends the episode.
        grid_points: points per axis (>= 1; odd for ``around-tmm``, so TMM's action is on the grid;
            default 5 around TMM, 7 over the full space). ``grid_points=1`` around TMM is TMM itself.
        robot, strategy, gains: TMM's (the env's robot and strategy by default).

    Every candidate is clipped to the SI action space first, so the action returned is the one scored.

    Raises:
        ValueError: naming the argument: no env or one without ``get_state``/``set_state``, an env
            rendering during hops, an unknown ``action_set``, a bad ``horizon_hops`` or ``grid_points``.
    """

    name = "predictive-sampling"

    def __init__(
        self,
        env: Any,
        action_set: str = "around-tmm",
        horizon_hops: int = 1,
        grid_points: int | None = None,
        robot: Any = None,
        strategy: Any = None,
        gains: PolicyConfig | None = None,
    ) -> None:
        base = getattr(env, "unwrapped", env)
        if env is None or not (hasattr(base, "get_state") and hasattr(base, "set_state")):
            raise ValueError("env must be a SlipHopper-v0 env (with get_state/set_state): predictive-sampling "
                             f"steps its candidates on it, got {type(env).__name__}")
        require_si_actions(env, "the oracle 'predictive-sampling'")
        if getattr(base, "render_mode", None) in IN_HOP_RENDER_MODES:
            raise ValueError(f"env must not render during hops (render_mode {base.render_mode!r}): the "
                             "candidates' hops would be drawn; use render_mode=None or 'rgb_array'")
        if action_set not in ACTION_SETS:
            raise ValueError(f"action_set must be one of {list(ACTION_SETS)}, got {action_set!r}")
        if isinstance(horizon_hops, bool) or not isinstance(horizon_hops, (int, np.integer)) or horizon_hops < 1:
            raise ValueError(f"horizon_hops must be an integer >= 1, got {horizon_hops!r}")
        if grid_points is None:
            grid_points = DEFAULT_GRID_POINTS[action_set]
        if isinstance(grid_points, bool) or not isinstance(grid_points, (int, np.integer)) or grid_points < 1:
            raise ValueError(f"grid_points must be an integer >= 1, got {grid_points!r}")
        if action_set == "around-tmm" and grid_points % 2 == 0:
            raise ValueError(f"grid_points must be odd for action_set 'around-tmm' (TMM's action on the grid), "
                             f"got {grid_points}")
        env_robot, env_strategy = env_robot_and_strategy(env)
        self._env = base
        self.action_set = action_set
        self.horizon_hops = int(horizon_hops)
        self.grid_points = int(grid_points)
        self._low = np.asarray(base.si_action_space.low, dtype=np.float32)
        self._high = np.asarray(base.si_action_space.high, dtype=np.float32)
        self._tmm = ClosedFormPolicy("tmm", robot=robot or env_robot, strategy=strategy or env_strategy, gains=gains)
        #: The scores (summed reward) of the last apex's candidates, in candidate order.
        self.last_scores: np.ndarray | None = None
        #: The last apex's candidates (SI, float32, shape (N, 2)), in order; the chosen one is the argmax.
        self.last_candidates: np.ndarray | None = None
        self.last_decision: Decision | None = None

    def reset(self) -> None:
        """Forget TMM's PID state and the last decision (call at the start of every episode)."""
        self._tmm.reset()
        self.last_decision = self.last_scores = self.last_candidates = None

    def candidates(self, observation: np.ndarray) -> np.ndarray:
        """The candidate SI actions at this apex, float32 of shape (N, 2), clipped to the SI bounds (for
        ``around-tmm`` TMM's own first, then the grid row by row; advances TMM's PID state once)."""
        if self.action_set == "around-tmm":
            stiffness, angle = (float(x) for x in self._tmm.act(observation))
            n = self.grid_points
            unit = np.linspace(-1.0, 1.0, n) if n > 1 else np.zeros(1)  # linspace(a, b, 1) would be [a]
            factors = 1.0 + STIFFNESS_REACH * unit
            offsets = np.radians(ANGLE_REACH_DEG * unit)
            centre = (n // 2, n // 2)
            order = [centre] + [(i, j) for i in range(n) for j in range(n) if (i, j) != centre]
            grid = [(stiffness * factors[i], angle + offsets[j]) for i, j in order]
        else:
            low, high = self._low.astype(np.float64), self._high.astype(np.float64)
            stiffnesses = np.geomspace(low[0], high[0], self.grid_points)
            angles = np.linspace(low[1], high[1], self.grid_points)
            grid = [(k, a) for k in stiffnesses for a in angles]
        return np.clip(np.array(grid, dtype=np.float32), self._low, self._high)

    def score(self, action: np.ndarray) -> float:
        """The env's reward summed over ``horizon_hops`` hops holding ``action``, from the env's present
        state, which is restored afterwards (snapshot, step, restore)."""
        env = self._env
        snapshot = env.get_state()
        total = 0.0
        try:
            for _ in range(self.horizon_hops):
                _, reward, terminated, truncated, _ = env.step(action)
                total += float(reward)
                if terminated or truncated:
                    break
        finally:
            env.set_state(snapshot)
        return total

    def act(self, observation: np.ndarray, deterministic: bool = True) -> np.ndarray:
        """The best candidate for this apex (the first of equal scores), float32 ``[N/m, rad]``.

        Raises ValueError naming ``observation`` unless it is the driven env's present observation: the
        candidates are scored from the env's state, so another env's observation would be answered with
        this env's best action.
        """
        observation = np.asarray(observation, dtype=np.float32)
        present = self._env.episode.observation
        if observation.shape != present.shape or not np.array_equal(observation, present):
            raise ValueError("observation must be the present observation of the env predictive-sampling drives "
                             "(it scores its candidates from that env's state)")
        candidates = self.candidates(observation)
        scores = np.array([self.score(action) for action in candidates])
        best = int(np.argmax(np.where(np.isnan(scores), -np.inf, scores)))  # the first of equal maxima
        self.last_candidates, self.last_scores = candidates, scores
        tmm = self._tmm.last_decision
        self.last_decision = Decision(
            stiffness_n_per_m=float(candidates[best, 0]),
            touchdown_angle_rad=float(candidates[best, 1]),
            desired_stance_time_s=tmm.desired_stance_time_s if tmm is not None else math.nan,
            touchdown_vertical_speed_m_per_s=tmm.touchdown_vertical_speed_m_per_s if tmm is not None else math.nan,
            speed_error_m_per_s=tmm.speed_error_m_per_s if tmm is not None else math.nan,
        )
        return candidates[best].copy()
