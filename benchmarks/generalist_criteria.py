"""The sweep criteria of a generalist residual, from sweep CSVs: in every cell TMM holds, does the
generalist hold too, with a settled speed RMSE at most TMM's + 0.02 m/s, and is its mean settled RMSE over
those cells at most 0.6 x TMM's?

    python benchmarks/generalist_criteria.py reports/sweep/sweep.csv [more sweep.csv ...]

Every CSV is a ``slip-bench sweep`` output; TMM's rows come from the first one that has them, and each CSV
with ``ppo-generalist`` rows is checked against them (one line each: e.g. one sweep per training seed).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from evaluation.sweep.sweep_rows import parse_csv

MARGIN_M_PER_S = 0.02
MEAN_RATIO = 0.6
CELL = ("speed_m_per_s", "leg_rest_length_m", "mass_kg", "seed")


def policy_rows(path: Path, policy: str) -> dict[tuple[str, ...], dict[str, str]]:
    """``policy``'s rows of a sweep CSV by cell (the sweep's own parser: a file of another tool is an error)."""
    return {tuple(r[k] for k in CELL): r for r in parse_csv(path.read_text()) if r["policy"] == policy}


def check(tmm: dict, generalist: dict) -> dict:
    """The criteria's figures for one generalist's rows against TMM's (cells keyed alike)."""
    held = [cell for cell, row in tmm.items() if row["fell"] == "0"]
    missing = [cell for cell in held if cell not in generalist]
    if missing:
        raise ValueError(f"the generalist's CSV lacks {len(missing)} of TMM's held cells, e.g. {missing[0]}")
    fell = [cell for cell in held if generalist[cell]["fell"] != "0"]
    kept = [cell for cell in held if cell not in fell]
    excess = {cell: float(generalist[cell]["speed_rmse_settled_m_per_s"])
              - float(tmm[cell]["speed_rmse_settled_m_per_s"]) for cell in kept}
    over = sorted((cell for cell, e in excess.items() if e > MARGIN_M_PER_S), key=lambda c: -excess[c])
    mean_tmm = sum(float(tmm[c]["speed_rmse_settled_m_per_s"]) for c in held) / len(held)
    mean_generalist = (sum(float(generalist[c]["speed_rmse_settled_m_per_s"]) for c in kept) / len(kept)
                       if kept else float("nan"))
    worst = max(excess, key=excess.get) if excess else None
    return {"held_by_tmm": len(held), "fell": fell, "over_margin": over, "excess": excess, "worst": worst,
            "mean_tmm": mean_tmm, "mean_generalist": mean_generalist}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("csvs", type=Path, nargs="+")
    args = parser.parse_args(argv)
    tmm = next((rows for rows in (policy_rows(p, "tmm") for p in args.csvs) if rows), None)
    if tmm is None:
        raise ValueError("no CSV has tmm rows")
    passed = True
    for path in args.csvs:
        generalist = policy_rows(path, "ppo-generalist")
        if not generalist:
            continue
        figures = check(tmm, generalist)
        ratio = figures["mean_generalist"] / figures["mean_tmm"]
        ok = not figures["fell"] and not figures["over_margin"] and ratio <= MEAN_RATIO
        passed &= ok
        worst = figures["worst"]
        worst_text = ("no cell held" if worst is None else
                      f"worst excess {figures['excess'][worst]:+.3f} m/s at (speed, leg, mass, seed) {worst}")
        print(f"{path}: TMM holds {figures['held_by_tmm']} cells; the generalist falls in {len(figures['fell'])}"
              f"{' ' + str(figures['fell']) if figures['fell'] else ''}; {len(figures['over_margin'])} over TMM + "
              f"{MARGIN_M_PER_S} m/s{' ' + str(figures['over_margin'][:5]) if figures['over_margin'] else ''}; "
              f"{worst_text}; "
              f"mean settled RMSE {figures['mean_generalist']:.3f} vs TMM {figures['mean_tmm']:.3f} m/s "
              f"= {ratio:.2f} x (target <= {MEAN_RATIO}): {'met' if ok else 'NOT met'}")
    return 0 if passed else 1


if __name__ == "__main__":
    sys.exit(main())
