"""From trained runs and their test episodes to the report's numbers (a plain dict, the report's JSON).

Per learner and test profile: the speed-RMSE ratio to TMM, one per (run, test seed) (the same seed's TMM
episode is the reference), as IQM with its 95 % CI, the probability of improvement over TMM (a ratio
below TMM's 1), the falls, and the cost-of-transport ratio to TMM's (IQM with its 95 % CI: what the
tracking costs in actuator work per distance). Per learner: the validation learning curve (speed RMSE against hops,
IQM with CI bands) and the hops until a run first beats TMM on validation (an evaluation with a lower
speed RMSE than TMM's on the same episode, without a fall; a run that never does counts as its whole
budget, and the report says how many did not).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from evaluation.rl_benchmark.statistics import (
    iqm_curve_with_ci,
    iqm_with_ci,
    probability_of_improvement,
)


@dataclasses.dataclass(frozen=True)
class TrainedRun:
    """A finished run of a learner: its seed, folder, best model and validation history."""

    learner: str
    seed: int
    run_dir: str
    model_path: str
    history: Mapping[str, Any]


def ratio_matrix(run_rmse: np.ndarray, tmm_rmse: np.ndarray) -> np.ndarray:
    """``(runs, seeds)`` speed RMSEs divided by TMM's of the same seed (``(seeds,)``)."""
    return np.asarray(run_rmse, float) / np.asarray(tmm_rmse, float)[None, :]


def first_beat(history: Mapping[str, Any], tmm_rmse: float, tmm_hops: int) -> int | None:
    """The first evaluation's timestep (hops) whose speed RMSE is below ``tmm_rmse`` without a fall, else None."""
    for step, rmse, lengths in zip(history["timesteps"], history["speed_rmse"], history["ep_lengths"], strict=True):
        if rmse < tmm_rmse and min(lengths) >= tmm_hops:
            return int(step)
    return None


def summarise(
    learners: Sequence[str],
    runs: Mapping[str, list[TrainedRun]],
    test_rmse: Mapping[tuple[str, str, int], float],
    test_fell: Mapping[tuple[str, str, int], bool],
    tmm_test: Mapping[tuple[str, int], float],
    tmm_validation: tuple[float, int],
    profiles: Sequence[str],
    test_seeds: Sequence[int],
    budget_hops: int,
    reps: int,
    seed: int,
    *,
    test_cost: Mapping[tuple[str, str, int], float] | None = None,
    tmm_cost: Mapping[tuple[str, int], float] | None = None,
) -> dict[str, Any]:
    """The report's numbers. ``test_rmse[(run_dir, profile, seed)]``, ``tmm_test[(profile, seed)]``;
    ``tmm_validation`` is TMM's (speed RMSE, hops) on the validation episode; ``test_cost`` and ``tmm_cost``
    (same keys) the episodes' mean costs of transport, for the cost ratio (left out when not given)."""
    tmm_val_rmse, tmm_val_hops = tmm_validation
    out: dict[str, Any] = {"learners": {}, "tmm": {
        "test_speed_rmse_m_per_s": {p: [tmm_test[(p, s)] for s in test_seeds] for p in profiles},
        "validation_speed_rmse_m_per_s": tmm_val_rmse,
    }}
    ratios: dict[str, dict[str, np.ndarray]] = {}
    for learner in learners:
        trained = runs.get(learner, [])
        if not trained:
            out["learners"][learner] = {"runs": 0}
            continue
        entry: dict[str, Any] = {"runs": len(trained), "seeds": [r.seed for r in trained], "profiles": {}}
        ratios[learner] = {}
        for profile in profiles:
            rmse = np.array([[test_rmse[(r.run_dir, profile, s)] for s in test_seeds] for r in trained])
            ratio = ratio_matrix(rmse, [tmm_test[(profile, s)] for s in test_seeds])
            ratios[learner][profile] = ratio
            falls = sum(test_fell[(r.run_dir, profile, s)] for r in trained for s in test_seeds)
            entry["profiles"][profile] = {
                "ratio_to_tmm": iqm_with_ci(ratio, reps, seed),
                "probability_of_improvement_over_tmm": probability_of_improvement(
                    ratio, np.ones((1, len(test_seeds))), reps, seed),
                "falls": int(falls),
                "episodes": int(ratio.size),
                "per_run_ratio": ratio.tolist(),
            }
            if test_cost is not None and tmm_cost is not None:
                cost = np.array([[test_cost[(r.run_dir, profile, s)] for s in test_seeds] for r in trained])
                cost_ratio = ratio_matrix(cost, [tmm_cost[(profile, s)] for s in test_seeds])
                entry["profiles"][profile]["cost_of_transport_ratio_to_tmm"] = iqm_with_ci(cost_ratio, reps, seed)
                entry["profiles"][profile]["per_run_cost_ratio"] = cost_ratio.tolist()
        points = min(len(r.history["timesteps"]) for r in trained)
        curves = np.array([r.history["speed_rmse"][:points] for r in trained], dtype=float)
        entry["learning_curve"] = {"timesteps": list(trained[0].history["timesteps"][:points]),
                                   **iqm_curve_with_ci(curves, reps, seed)}
        beats = [first_beat(r.history, tmm_val_rmse, tmm_val_hops) for r in trained]
        censored = np.array([[b if b is not None else budget_hops] for b in beats], dtype=float)
        entry["hops_to_beat_tmm_on_validation"] = {
            **iqm_with_ci(censored, reps, seed), "per_run": beats,
            "never": int(sum(b is None for b in beats)),
        }
        out["learners"][learner] = entry
    pairs = [(a, b) for a in ratios for b in ratios if a != b and a.endswith("-residual") and b.endswith("-scratch")]
    out["residual_vs_scratch"] = {
        f"{a} vs {b}": {p: probability_of_improvement(ratios[a][p], ratios[b][p], reps, seed) for p in profiles}
        for a, b in pairs
    }
    return out


def headroom_matrix(run_rmse: np.ndarray, tmm_rmse: np.ndarray, oracle_rmse: np.ndarray) -> np.ndarray:
    """``(RMSE_policy - RMSE_oracle) / (RMSE_TMM - RMSE_oracle)`` per (run, test seed): 1 = no better than TMM,
    0 = as good as the oracle, < 0 better than it. ``run_rmse`` ``(runs, seeds)``, the others ``(seeds,)``.

    Raises ValueError when the oracle is not below TMM on a seed (no headroom to measure against)."""
    tmm, oracle = np.asarray(tmm_rmse, float), np.asarray(oracle_rmse, float)
    if not np.all(oracle < tmm):
        raise ValueError(f"the oracle's speed RMSE {oracle.tolist()} is not below TMM's {tmm.tolist()} on every seed")
    return (np.asarray(run_rmse, float) - oracle[None, :]) / (tmm - oracle)[None, :]


def oracle_summary(
    learners: Mapping[str, list[TrainedRun]],
    test_rmse: Mapping[tuple[str, str, int], float],
    tmm_test: Mapping[tuple[str, int], float],
    oracle_test: Mapping[tuple[str, str, int], tuple[float, bool]],
    action_sets: Sequence[str],
    profiles: Sequence[str],
    test_seeds: Sequence[int],
    reps: int,
    seed: int,
) -> dict[str, Any]:
    """The oracle's speed RMSE and falls per action set and profile, its RMSE ratio to TMM (mean over the test
    seeds), and every learner's headroom to the first set (IQM with its 95 % CI over runs x test seeds; None
    with the reason where the oracle is not below TMM). ``oracle_test[(set, profile, seed)]`` = (RMSE, fell)."""
    out: dict[str, Any] = {"action_sets": {}, "reference": action_sets[0], "headroom": {}}
    for action_set in action_sets:
        out["action_sets"][action_set] = {p: {
            "speed_rmse_m_per_s": [oracle_test[(action_set, p, s)][0] for s in test_seeds],
            "falls": int(sum(oracle_test[(action_set, p, s)][1] for s in test_seeds)),
            "ratio_to_tmm_mean": float(np.mean([oracle_test[(action_set, p, s)][0] / tmm_test[(p, s)]
                                                for s in test_seeds])),
        } for p in profiles}
    reference = action_sets[0]
    for learner, trained in learners.items():
        if not trained:
            continue
        out["headroom"][learner] = {}
        for p in profiles:
            rmse = np.array([[test_rmse[(r.run_dir, p, s)] for s in test_seeds] for r in trained])
            try:
                matrix = headroom_matrix(rmse, [tmm_test[(p, s)] for s in test_seeds],
                                         [oracle_test[(reference, p, s)][0] for s in test_seeds])
            except ValueError as exc:
                out["headroom"][learner][p] = {"iqm": None, "reason": str(exc)}
                continue
            out["headroom"][learner][p] = {**iqm_with_ci(matrix, reps, seed), "per_run": matrix.tolist()}
    return out


def shipped_placement(run_ratios: np.ndarray, shipped_ratios: np.ndarray) -> dict[str, Any]:
    """Where a shipped model sits among a learner's runs on one profile.

    ``run_ratios``: ``(runs, test seeds)`` ratios to TMM; ``shipped_ratios``: ``(test seeds,)`` the shipped
    model's on the same episodes. Each is reduced to its mean over the test seeds; ``runs_better`` counts the
    runs with a lower mean (0: the shipped model is better than every run).
    """
    run_means = np.asarray(run_ratios, float).mean(axis=1)
    shipped_mean = float(np.mean(shipped_ratios))
    return {
        "ratio_mean": shipped_mean,
        "per_test_seed": [float(r) for r in shipped_ratios],
        "runs_better": int(np.sum(run_means < shipped_mean)),
        "runs": int(run_means.size),
        "run_means": [float(r) for r in run_means],
    }
