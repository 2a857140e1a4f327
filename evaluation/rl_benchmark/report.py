"""The benchmark's ``report.md``: the ratio table, residual vs from scratch, hops to beat TMM, the runs, the method."""

from __future__ import annotations

from typing import Any


def _interval(entry: dict[str, float], key: str, digits: int = 2) -> str:
    return f"{entry[key]:.{digits}f} [{entry['ci_low']:.{digits}f}, {entry['ci_high']:.{digits}f}]"


def ratio_table(summary: dict[str, Any], profiles: list[str]) -> str:
    """Markdown: per learner and profile, IQM [95 % CI] of the ratio to TMM, P(improvement over TMM), falls,
    and the cost-of-transport ratio to TMM's (IQM [95 % CI])."""
    lines = ["| learner | profile | speed RMSE / TMM's, IQM [95 % CI] | P(better than TMM) [95 % CI] | falls | runs "
             "| cost of transport / TMM's, IQM [95 % CI] |",
             "| --- | --- | --- | --- | --- | --- | --- |"]
    for learner, entry in summary["learners"].items():
        if not entry.get("runs"):
            lines.append(f"| {learner} | all | no finished run | | | 0 |")
            continue
        for profile in profiles:
            cell = entry["profiles"][profile]
            poi = cell["probability_of_improvement_over_tmm"]
            cost = cell.get("cost_of_transport_ratio_to_tmm")
            lines.append(f"| {learner} | {profile} | {_interval(cell['ratio_to_tmm'], 'iqm')} | "
                         f"{_interval(poi, 'probability')} | {cell['falls']} of {cell['episodes']} | {entry['runs']} "
                         f"| {_interval(cost, 'iqm') if cost else 'n/a'} |")
    return "\n".join(lines)


def run_lines(runs: dict[str, list[dict[str, Any]]]) -> list[str]:
    """The report's ``## Runs`` list: per learner and seed, the run's status, how it came (trained, reused or
    resumed) and its error, one markdown item a run (the main and the robust report's)."""
    lines = []
    for learner, outcomes in runs.items():
        for outcome in outcomes:
            how = ("reused" if outcome["reused"] else
                   f"resumed from {outcome['resumed_from']}" if outcome["resumed_from"] else "trained")
            error = f": {outcome['error']}" if outcome["error"] else ""
            lines.append(f"- {learner} seed {outcome['seed']}: {outcome['status']} ({how}){error}")
    return lines


def markdown_report(summary: dict[str, Any], profiles: list[str]) -> str:
    """The whole ``report.md`` from the report's JSON content."""
    config, method = summary["config"], summary["method"]
    tmm = summary["tmm"]["test_speed_rmse_m_per_s"]
    parts = [
        "# RL benchmark: learners against TMM" + (" (quick)" if config["quick"] else ""),
        "",
        f"{config['seeds']} seeds per learner, {summary['budget_hops']} training hops each (one env step is one "
        f"hop); each run's best model on the validation profile, tested on {', '.join(profiles)} with test seeds "
        f"{list(config['test_seeds'])}. A ratio below 1 tracks the target speed better than TMM (the same "
        "profile and seed).",
        "",
        "## Speed-RMSE ratio to TMM",
        "",
        ratio_table(summary, profiles),
        "",
        "TMM's speed RMSE (m/s) per test seed: " + "; ".join(
            f"{p} {', '.join(f'{v:.3f}' for v in tmm[p])}" for p in profiles) + ".",
        "",
    ]
    if summary["residual_vs_scratch"]:
        parts += ["## Residual vs from scratch", "",
                  "Probability that a run of the first learner has a lower ratio than a run of the second "
                  "(per test seed, averaged), with its 95 % CI:", "",
                  "| comparison | " + " | ".join(profiles) + " |", "| --- |" + " --- |" * len(profiles)]
        for pair, by_profile in summary["residual_vs_scratch"].items():
            parts.append(f"| {pair} | " + " | ".join(_interval(by_profile[p], "probability") for p in profiles) + " |")
        parts.append("")
    for learner, placed in summary.get("shipped", {}).items():
        parts += [f"## The shipped {learner} model in the spread", "",
                  f"`{placed['model']}` (seed {placed['seed']}, {placed['trained_hops']} training hops) on the same "
                  "test episodes: its ratio to TMM, the mean over the test seeds, against the same mean of each "
                  "of this benchmark's runs.", "",
                  "| profile | shipped model's ratio | runs with a lower ratio | the runs' ratios |",
                  "| --- | --- | --- | --- |"]
        for profile in profiles:
            cell = placed["profiles"][profile]
            runs = ", ".join(f"{r:.2f}" for r in sorted(cell["run_means"]))
            parts.append(f"| {profile} | {cell['ratio_mean']:.2f} | {cell['runs_better']} of {cell['runs']} | {runs} |")
        parts.append("")
    oracle = summary.get("oracle")
    if oracle:
        parts += ["## Headroom to the predictive-sampling oracle", "",
                  "The oracle tries a grid of candidate actions on a copy of the simulator at every apex and keeps "
                  "the best by the env's reward over one hop (`baselines/predictive_sampling.py`): a ceiling for a "
                  "greedy per-hop policy with a perfect model, not a controller a robot could run. Its speed RMSE "
                  "as a ratio to TMM's (mean over the test seeds) and its falls:", "",
                  "| candidates | " + " | ".join(profiles) + " |", "| --- |" + " --- |" * len(profiles)]
        for action_set, by_profile in oracle["action_sets"].items():
            parts.append(f"| {action_set} | " + " | ".join(
                f"{by_profile[p]['ratio_to_tmm_mean']:.2f} ({by_profile[p]['falls']} falls)" for p in profiles) + " |")
        parts += ["", f"Headroom `(RMSE - RMSE_oracle) / (RMSE_TMM - RMSE_oracle)` against `{oracle['reference']}` "
                  "(1 = TMM, 0 = the oracle), IQM [95 % CI] over runs x test seeds:", "",
                  "| policy | " + " | ".join(profiles) + " |", "| --- |" + " --- |" * len(profiles)]
        for learner, by_profile in oracle["headroom"].items():
            cells = [_interval(by_profile[p], "iqm") if by_profile[p].get("iqm") is not None else "n/a (oracle not "
                     "below TMM)" for p in profiles]
            parts.append(f"| {learner} | " + " | ".join(cells) + " |")
        parts.append("")
    parts += ["## Hops to first beat TMM on validation", "",
              f"TMM's validation speed RMSE: {summary['tmm']['validation_speed_rmse_m_per_s']:.3f} m/s. An evaluation "
              "beats it with a lower speed RMSE on the same episode and no fall; a run that never does counts as "
              "its whole budget.", "",
              "| learner | hops, IQM [95 % CI] | runs that never beat TMM |", "| --- | --- | --- |"]
    for learner, entry in summary["learners"].items():
        if entry.get("runs"):
            hops = entry["hops_to_beat_tmm_on_validation"]
            parts.append(f"| {learner} | {_interval(hops, 'iqm', 0)} | {hops['never']} of {entry['runs']} |")
    parts += ["", "Learning curves: `learning_curves.png` (validation speed RMSE against hops, IQM over runs with "
              "95 % CI bands, TMM dashed); ratios: `ratios.png`.", "", "## Runs", ""]
    parts += run_lines(summary["runs"])
    wall = summary["wall_time_s"]
    parts += ["", "## Method", "",
              f"Statistics: {method['statistics']}, {method['bootstrap_samples']} bootstrap samples "
              f"(seed {method['bootstrap_seed']}), 95 % intervals; IQM = interquartile mean over runs x test seeds "
              "(rliable's aggregate_iqm); probability of improvement = rliable's probability_of_improvement "
              "(Mann-Whitney per test seed, averaged). Runs: one task each, seeds from each learner's ppo.seed; "
              f"training on {summary['backend']['training']} ({wall['training']:.0f} s), evaluation on "
              f"{summary['backend']['evaluation']} ({wall['evaluation']:.0f} s). Training runs and models: "
              f"`{summary['training_folder']}`.", ""]
    return "\n".join(parts)
