"""The robust track's ``report.md`` and figures, from the report's JSON content
(:mod:`evaluation.rl_benchmark.robust_summary`)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

from matplotlib.figure import Figure

from evaluation.rl_benchmark.report import run_lines


def _num(value: Any, digits: int = 2) -> str:
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "n/a"
    return f"{value:.{digits}f}"


def _interval(entry: dict[str, Any], key: str = "iqm", digits: int = 2) -> str:
    return f"{_num(entry[key], digits)} [{_num(entry['ci_low'], digits)}, {_num(entry['ci_high'], digits)}]"


def _rate(stats: dict[str, Any]) -> str:
    low, high = stats["fall_rate_ci95"]
    rate = _num(100 * stats["fall_rate"], 1)
    return f"{stats['falls']}/{stats['runs']} = {rate} % [{100 * low:.1f}, {100 * high:.1f}]"


def condition_table(summary: dict[str, Any], only_top: bool) -> str:
    """Markdown: per condition (the mixes and each family's top, or every sweep point) and row, the fall rate
    with its Wilson interval, McNemar's p against TMM (b/c), hops to the fall, settled RMSE of the held runs,
    and a learner's fall rate per seed as IQM [95 % CI]."""
    lines = ["| condition | row | falls, rate [Wilson 95 %] | McNemar vs TMM: p (b/c) | median fall hop | "
             "settled RMSE held (m/s) | fall rate over seeds, IQM [95 % CI] |",
             "| --- | --- | --- | --- | --- | --- | --- |"]
    for name, entry in summary["conditions"].items():
        if only_top and not entry["top"]:
            continue
        for row, stats in entry["rows"].items():
            test = stats["mcnemar_vs_tmm"]
            paired = "baseline" if test is None else f"{_num(test['p'], 3)} ({test['b']}/{test['c']})"
            seeds = stats.get("fall_rate_over_seeds")
            lines.append(f"| {name} | {row} | {_rate(stats)} | {paired} | {_num(stats['median_hop_of_fall'], 1)} | "
                         f"{_num(stats['settled_speed_rmse_held_m_per_s'], 3)} | "
                         f"{_interval(seeds) if seeds else ''} |")
    return "\n".join(lines)


def score_table(summary: dict[str, Any]) -> str:
    """Markdown: each row's robustness score per family (fraction of its sweep survived) and the mean."""
    scores = summary["robustness_score"]
    families = list(next(iter(scores.values()))["per_family"]) if scores else []
    lines = ["| row | " + " | ".join(families) + " | mean | mean over seeds, IQM [95 % CI] |",
             "| --- |" + " --- |" * (len(families) + 2)]
    for row, entry in scores.items():
        over = entry.get("mean_over_seeds")
        lines.append(f"| {row} | " + " | ".join(_num(entry["per_family"][f]) for f in families)
                     + f" | {_num(entry['mean'])} | {_interval(over) if over else ''} |")
    return "\n".join(lines)


def flat_table(summary: dict[str, Any]) -> str:
    lines = ["| row | profile | speed RMSE / TMM's, IQM [95 % CI] | falls |", "| --- | --- | --- | --- |"]
    for row, profiles in summary["flat_profiles"].items():
        for profile, cell in profiles.items():
            lines.append(f"| {row} | {profile} | {_interval(cell['ratio_to_tmm'])} | {cell['falls']} of "
                         f"{cell['episodes']} |")
    return "\n".join(lines)


def markdown_report(summary: dict[str, Any]) -> str:
    """The whole ``report.md``."""
    config = summary["config"]
    split = summary["held_out"]
    parts = [
        "# RL benchmark, robust track: learners trained under randomisation" + (" (quick)" if config["quick"] else ""),
        "",
        f"{config['seeds']} seeds per learner, {summary['budget_hops']} training hops each (one env step is one hop); "
        "each run's best model on its validation episode. Every row runs the same seeded test episodes (paired "
        "runs); a learner's runs are split over its seeds, so its pooled row pairs run for run with TMM's.",
        "",
        "## Held-out split",
        "",
        f"Test seeds {split['test_seeds'][0]}..{split['test_seeds'][1]}; training used seeds "
        f"{', '.join(str(s) for s in split['training_seeds'])}. Held-out family: {split['held_out_family']} "
        "(no learner trains on it). Each family's top test magnitude against the training range's top:",
        "",
        "| family | top test magnitude | training top per learner |",
        "| --- | --- | --- |",
    ]
    for family, cell in split["tops"].items():
        tops = ", ".join(f"{row} {_num(top, 3) if top is not None else 'not trained'}"
                         for row, top in cell["training_top"].items())
        parts.append(f"| {family} | {cell['test_top']:g} | {tops} |")
    parts += ["", "## Flat profiles", "", flat_table(summary), "",
              "## Mixes and each family at its top magnitude", "", condition_table(summary, only_top=True), "",
              "## Robustness score", "",
              "Per family, the fraction of its magnitude sweep survived (the mean over its magnitudes of the share of "
              "runs that did not fall), and its mean over the families (RealAIGym's leaderboard score).", "",
              score_table(summary), "",
              "## Every sweep point", "", condition_table(summary, only_top=False), ""]
    if summary["criteria"]:
        parts += ["## Acceptance criteria", "", "| learner | condition | rule | numbers | pass |",
                  "| --- | --- | --- | --- | --- |"]
        for learner, entry in summary["criteria"].items():
            for check in entry["checks"]:
                if "ratio_iqm" in check:
                    numbers = (f"ratio {_num(check['ratio_iqm'])}, upper {_num(check['ratio_ci_high'])}, "
                               f"falls {check['falls']}")
                else:
                    numbers = (f"{_num(100 * check['fall_rate'], 1)} % vs TMM {_num(100 * check['tmm_fall_rate'], 1)} %"
                               f", p {_num(check['p'], 3)}")
                parts.append(f"| {learner} | {check['condition']} | {check['rule']} | {numbers} | "
                             f"{'yes' if check['pass'] else 'no'} |")
        parts.append("")
    parts += ["Learning curves: `learning_curves.png` (validation speed RMSE against hops, IQM over runs with 95 % "
              "bands, TMM's on the same validation episode dashed). Every run's row: `runs.csv`.", "", "## Runs", ""]
    parts += run_lines(summary["runs"])
    wall, method = summary["wall_time_s"], summary["method"]
    parts += ["", "## Method", "",
              f"Fall rates with Wilson 95 % intervals and McNemar's exact test against TMM on the paired runs "
              f"(SciPy's binomtest); IQM over a learner's seeds with {method['statistics']}, "
              f"{method['bootstrap_samples']} samples (seed {method['bootstrap_seed']}). Evaluation: "
              f"{summary['evaluation']['hops_upper_bound']} hops at most ({summary['evaluation']['runs']} runs). "
              f"Training on {summary['backend']['training']} ({wall['training']:.0f} s), evaluation on "
              f"{summary['backend']['evaluation']} ({wall['evaluation']:.0f} s). Training runs and models: "
              f"`{summary['training_folder']}`.", ""]
    return "\n".join(parts)


def plot_learning_curves(summary: dict[str, Any], path: Path) -> None:
    """Validation speed RMSE (m/s) against hops: each learner's IQM over runs with its 95 % band, TMM dashed."""
    fig = Figure(figsize=(7, 4))
    ax = fig.subplots()
    for learner, curve in summary["learning_curves"].items():
        line = ax.plot(curve["timesteps"], curve["iqm"], marker=".", label=f"{learner} (IQM, {curve['runs']} runs)")
        ax.fill_between(curve["timesteps"], curve["ci_low"], curve["ci_high"], color=line[0].get_color(), alpha=0.2)
    ax.axhline(summary["tmm_validation_speed_rmse_m_per_s"], color="k", ls="--", label="TMM")
    ax.set_yscale("log")
    ax.set_xlabel("training hops")
    ax.set_ylabel("validation speed RMSE (m/s, log)")
    ax.set_title("Learning curves on the (disturbed) validation episode, 95 % CI bands", fontsize=10)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
