"""Tracking against work: the ``ppo-residual`` figures of several ``slip-bench evaluate`` reports, grouped.

Each ``LABEL=FOLDER`` is one evaluation report (``metrics.json``) of one trained model, e.g. one training seed
of one ``energy_cost_weight``; the reports of a label are that label's seeds. Prints, per label, the mean and
the spread (population std, min-max) over its models of the speed RMSE, the cost of transport, the positive
work per hop and the median peak GRF, each the model's mean over the report's test seeds, and from its per-hop
logs the mean hop duration and the positive work per second.

    slip-bench train --seeds 3 --out runs/energy-0.1 training.energy_cost_weight=0.1 \\
        training.eval_every_steps=2048 training.checkpoint_every_steps=2048
    slip-bench evaluate --policies ppo-residual --model runs/energy-0.1/seed-1000/best/best_model.zip \\
        --profile ultra --seeds 3 --out runs/energy-eval/w0.1-seed-1000        # and so on per seed
    python benchmarks/energy_tradeoff.py w0.1=runs/energy-eval/w0.1-seed-1000 w0.1=... w0=...
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from evaluation.runs.run_cache import read_run_csv
from evaluation.runs.run_spec import RunSpec

FIGURES = (("speed_rmse", "speed RMSE (m/s)", 3), ("cost_of_transport", "cost of transport", 3),
           ("positive_work", "positive work (J/hop)", 1), ("peak_grf_median", "peak GRF, median (BW)", 2),
           ("hop_duration", "hop duration (s)", 4), ("power", "positive work per second (W)", 0))


def hop_figures(folder: Path, policy: str) -> tuple[float, float]:
    """(mean hop duration s, positive work per second W) over the measured hops of ``policy``'s logs."""
    durations, work = [], []
    for path in sorted((folder / "logs").glob(f"*__{policy}__*.csv")):
        columns = read_run_csv(RunSpec.from_key(path.stem), path).columns
        measured = np.isfinite(columns["hop_duration_s"])
        durations.append(columns["hop_duration_s"][measured])
        work.append((columns["leg_positive_work_j"] + columns["hip_positive_work_j"])[measured])
    duration, positive = np.concatenate(durations), np.concatenate(work)
    return float(np.mean(duration)), float(np.sum(positive) / np.sum(duration))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("reports", nargs="+", help="LABEL=FOLDER, one slip-bench evaluate report per model")
    parser.add_argument("--policy", default="ppo-residual")
    args = parser.parse_args()
    groups: dict[str, list[dict]] = {}
    for item in args.reports:
        label, sep, folder = item.partition("=")
        if not sep:
            raise SystemExit(f"{item!r}: expected LABEL=FOLDER")
        metrics = json.loads((Path(folder) / "metrics.json").read_text())
        if args.policy not in metrics:
            raise SystemExit(f"{folder}/metrics.json has no {args.policy!r}")
        duration, power = hop_figures(Path(folder), args.policy)
        groups.setdefault(label, []).append({**{key: metrics[args.policy][key]["mean"] for key, _, _ in FIGURES[:4]},
                                             "hop_duration": duration, "power": power})
    print("| label | models | " + " | ".join(name for _, name, _ in FIGURES) + " |")
    print("|---|---|" + "---|" * len(FIGURES))
    for label, runs in groups.items():
        cells = []
        for key, _, digits in FIGURES:
            values = np.array([run[key] for run in runs])
            cells.append(f"{values.mean():.{digits}f} ± {values.std():.{digits}f} "
                         f"({values.min():.{digits}f}-{values.max():.{digits}f})")
        print(f"| {label} | {len(runs)} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
