"""The robust track's numbers, from its rows (:data:`evaluation.rl_benchmark.robust_cells.ROBUST_COLUMNS`), its
flat-profile episodes and its learners' validation histories: a plain dict, the report's JSON.

Per row and condition: runs, falls and the fall rate with its Wilson 95 % interval, McNemar's exact test
against TMM on the paired runs (same condition, speed and seed), the hops to the fall (median of the falling
runs' last hop index; the mean hops survived of all runs), and the settled speed RMSE over the runs that held
(mean). Per learner row also the same fall rate per training seed (each seed's share of the runs) as IQM over
the seeds with its stratified-bootstrap 95 % interval (rliable). Per row the robustness score of each
family: the fraction of its magnitude sweep survived (the mean over the sweep's magnitudes of the share of
runs that did not fall), and its mean over the families (the RealAIGym leaderboard's score); for a learner
also per seed, as IQM with its interval. On the flat profiles the speed-RMSE ratio to TMM on the same
profile and seed, IQM over runs x seeds with its interval, and the falls. The learning curves: validation
speed RMSE against hops, IQM over a learner's runs with 95 % bands, TMM's on the same validation episode.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from evaluation.rl_benchmark.robust_cells import Condition, RowPolicy
from evaluation.rl_benchmark.statistics import iqm_curve_with_ci, iqm_with_ci
from evaluation.rl_benchmark.summary import TrainedRun, ratio_matrix
from evaluation.shared.fall_statistics import fall_rate_stats, fell, paired_mcnemar_test
from evaluation.shared.journal import Row

#: The paired baseline of every McNemar test.
BASELINE = "tmm"


def fall_stats(rows: Sequence[Row]) -> dict[str, Any]:
    """Runs, falls, the fall rate with its Wilson 95 % interval, hops to the fall and the settled RMSE of the held
    runs (NaN where nothing was measured): :func:`evaluation.shared.fall_statistics.fall_rate_stats`."""
    fallen = [int(r["hops_survived"]) for r in rows if fell(r)]
    return fall_rate_stats(
        rows,
        median_hop_of_fall=float(np.median(fallen)) if fallen else math.nan,
        mean_hops_survived=float(np.mean([int(r["hops_survived"]) for r in rows])) if rows else math.nan,
    )


def _pair_key(row: Row) -> tuple[str, float, int]:
    return row["condition"], float(row["speed_m_per_s"]), int(row["seed"])


def paired_mcnemar(rows: Sequence[Row], baseline_rows: Sequence[Row]) -> dict[str, Any]:
    """McNemar's exact test of ``rows`` against ``baseline_rows`` on the runs they share (condition, speed, seed):
    ``pairs``, ``b`` (this row fell, the baseline held), ``c`` (the reverse), ``p`` (NaN without pairs)."""
    return paired_mcnemar_test(rows, baseline_rows, _pair_key)


def _per_seed(rows: Sequence[Row], seeds: Sequence[int]) -> list[list[Row]]:
    return [[r for r in rows if int(r["model_seed"]) == seed] for seed in seeds]


def _iqm(values: Sequence[float], reps: int, seed: int) -> dict[str, Any]:
    finite = [v for v in values if math.isfinite(v)]
    if len(finite) < 2:
        return {"iqm": finite[0] if finite else math.nan, "ci_low": math.nan, "ci_high": math.nan,
                "per_seed": list(values)}
    return {**iqm_with_ci(np.array(finite, dtype=float)[:, None], reps, seed), "per_seed": list(values)}


def robustness_scores(by_row_condition: Mapping[tuple[str, str], Sequence[Row]], rows: Sequence[RowPolicy],
                      conds: Sequence[Condition], reps: int, seed: int) -> dict[str, Any]:
    """Per row: each family's fraction of its sweep survived and their mean (learners also per seed, IQM)."""
    families: dict[str, list[Condition]] = {}
    for condition in conds:
        if not condition.is_mix:
            families.setdefault(condition.family, []).append(condition)
    out: dict[str, Any] = {}
    for row in rows:

        def score(select, name: str = row.name) -> dict[str, Any]:
            per_family = {}
            for family, points in families.items():
                rates = []
                for point in points:
                    runs = select(by_row_condition.get((name, point.name), []))
                    rates.append(1.0 - sum(fell(r) for r in runs) / len(runs) if runs else math.nan)
                per_family[family] = float(np.mean(rates))
            values = [v for v in per_family.values() if math.isfinite(v)]
            return {"per_family": per_family, "mean": float(np.mean(values)) if values else math.nan}

        entry: dict[str, Any] = score(lambda runs: list(runs))
        if row.models:
            seeds = [s for s, _ in row.models]
            per_seed = [score(lambda runs, s=s: [r for r in runs if int(r["model_seed"]) == s]) for s in seeds]
            entry["mean_over_seeds"] = _iqm([p["mean"] for p in per_seed], reps, seed)
            entry["per_family_over_seeds"] = {
                family: _iqm([p["per_family"][family] for p in per_seed], reps, seed) for family in families}
        out[row.name] = entry
    return out


def condition_table(cell_rows: Sequence[Row], rows: Sequence[RowPolicy], conds: Sequence[Condition], reps: int,
                    seed: int) -> tuple[dict[str, Any], dict[tuple[str, str], list[Row]]]:
    """Per condition and row: :func:`fall_stats`, McNemar against TMM, and for learners the per-seed IQM."""
    grouped: dict[tuple[str, str], list[Row]] = {}
    for r in cell_rows:
        grouped.setdefault((r["row"], r["condition"]), []).append(r)
    out: dict[str, Any] = {}
    for condition in conds:
        baseline = grouped.get((BASELINE, condition.name), [])
        entry: dict[str, Any] = {"family": condition.family, "magnitude": condition.magnitude,
                                 "speeds_m_per_s": list(condition.speeds_m_per_s), "hops": condition.hops,
                                 "seeds": len(condition.seeds), "top": condition.top, "mix": condition.is_mix,
                                 "rows": {}}
        for row in rows:
            mine = grouped.get((row.name, condition.name), [])
            stats: dict[str, Any] = fall_stats(mine)
            stats["mcnemar_vs_tmm"] = paired_mcnemar(mine, baseline) if row.name != BASELINE else None
            if row.models:
                seeds = [s for s, _ in row.models]
                per_seed = _per_seed(mine, seeds)
                stats["fall_rate_over_seeds"] = _iqm(
                    [sum(fell(r) for r in runs) / len(runs) if runs else math.nan for runs in per_seed], reps, seed)
                stats["settled_speed_rmse_over_seeds"] = _iqm(
                    [fall_stats(runs)["settled_speed_rmse_held_m_per_s"] for runs in per_seed], reps, seed)
            entry["rows"][row.name] = stats
        out[condition.name] = entry
    return out, grouped


def flat_profiles(rows: Sequence[RowPolicy], episodes: Mapping[tuple[str, str | None, str, int], Any],
                  profiles: Sequence[str], seeds: Sequence[int], reps: int, seed: int) -> dict[str, Any]:
    """Per row and flat profile: the speed-RMSE ratio to TMM (same profile and seed), IQM over runs x seeds with
    its 95 % interval (a row without models: one run), and the falls."""
    out: dict[str, Any] = {}
    for row in rows:
        models = [path for _, path in row.models] or [None]
        out[row.name] = {}
        for profile in profiles:
            tmm = [episodes[("tmm", None, profile, s)].speed_rmse_m_per_s for s in seeds]
            rmse = np.array([[episodes[(row.policy, m, profile, s)].speed_rmse_m_per_s for s in seeds] for m in models])
            falls = sum(episodes[(row.policy, m, profile, s)].fell for m in models for s in seeds)
            ratio = ratio_matrix(rmse, tmm)
            summary = (iqm_with_ci(ratio, reps, seed) if ratio.shape[0] >= 2
                       else {"iqm": float(np.mean(ratio)), "ci_low": math.nan, "ci_high": math.nan})
            out[row.name][profile] = {"ratio_to_tmm": summary, "falls": int(falls), "episodes": int(ratio.size),
                                      "per_run_ratio": ratio.tolist(),
                                      "speed_rmse_m_per_s": rmse.tolist()}
    return out


def learning_curves(trained: Mapping[str, Sequence[TrainedRun]], reps: int, seed: int) -> dict[str, Any]:
    """Per learner: the validation speed RMSE at each evaluation, IQM over its runs with 95 % bands."""
    out = {}
    for name, runs in trained.items():
        if not runs:
            continue
        points = min(len(r.history["timesteps"]) for r in runs)
        curves = np.array([r.history["speed_rmse"][:points] for r in runs], dtype=float)
        curve = iqm_curve_with_ci(curves, reps, seed) if len(runs) >= 2 else {
            "iqm": curves[0].tolist(), "ci_low": curves[0].tolist(), "ci_high": curves[0].tolist()}
        out[name] = {"timesteps": list(runs[0].history["timesteps"][:points]), "runs": len(runs), **curve}
    return out


def criteria(table: Mapping[str, Any], flat: Mapping[str, Any], learner_rows: Sequence[str],
             mixes: Sequence[str]) -> dict[str, Any]:
    """The robust track's acceptance rules, each learner row against TMM, as checks with their numbers:

    * each mix band whose speeds start at 10 m/s or more: fall rate at most half TMM's with McNemar p < 0.05,
      or, where TMM falls in under 4 % of runs, at most TMM's plus 1 point; bands below 10 m/s: at most TMM's
      plus 2 points (only ``field-mild`` is judged: ``field-harsh`` is reported, not ruled on);
    * every family's top magnitude: at most TMM's plus 3 points;
    * each flat profile: no fall, and the RMSE ratio's IQM at most 0.6 with its upper bound below 0.65.
    """
    out: dict[str, Any] = {}
    for learner in learner_rows:
        checks = []
        for name, entry in table.items():
            mine, tmm = entry["rows"].get(learner), entry["rows"].get(BASELINE)
            if mine is None or tmm is None or not mine["runs"]:
                continue
            rate, base = mine["fall_rate"], tmm["fall_rate"]
            if entry["mix"]:
                if entry["family"] != "field-mild" or entry["family"] not in mixes:
                    continue
                if min(entry["speeds_m_per_s"]) >= 10.0:
                    if base < 0.04:
                        ok, rule = rate <= base + 0.01, "rate <= TMM + 1 point (TMM < 4 %)"
                    else:
                        ok = rate <= base / 2 and mine["mcnemar_vs_tmm"]["p"] < 0.05
                        rule = "rate <= TMM / 2 and McNemar p < 0.05"
                else:
                    ok, rule = rate <= base + 0.02, "rate <= TMM + 2 points"
            elif entry["top"]:
                ok, rule = rate <= base + 0.03, "rate <= TMM + 3 points"
            else:
                continue
            checks.append({"condition": name, "rule": rule, "fall_rate": rate, "tmm_fall_rate": base,
                           "p": (mine["mcnemar_vs_tmm"] or {}).get("p"), "pass": bool(ok)})
        for profile, cell in flat.get(learner, {}).items():
            ratio = cell["ratio_to_tmm"]
            ok = cell["falls"] == 0 and ratio["iqm"] <= 0.6 and ratio["ci_high"] < 0.65
            checks.append({"condition": f"flat {profile}", "rule": "no fall, IQM <= 0.6, upper bound < 0.65",
                           "ratio_iqm": ratio["iqm"], "ratio_ci_high": ratio["ci_high"], "falls": cell["falls"],
                           "pass": bool(ok)})
        out[learner] = {"checks": checks, "all_pass": bool(checks) and all(c["pass"] for c in checks)}
    return out
