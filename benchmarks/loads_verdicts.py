"""The loads verdicts of the README, from a ``slip-bench run`` report's per-hop logs (the ultra profile, 1-15 m/s).

Prints, per policy over every seed's measured hops: the least-squares fit of the stance-mean vertical GRF
(body weights) against the impulse balance's ``m g T_hop / T_stance`` (slope, intercept, R^2) and the
Spearman correlation of that mean force with the stance time; then, per target-speed band, the medians of
the peak vertical GRF (BW) and of the cost of transport, and the speed RMSE, each policy beside TMM.

    python benchmarks/loads_verdicts.py reports              # the folder `slip-bench run` wrote
    python benchmarks/loads_verdicts.py reports --profile braking
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
from scipy import stats

from evaluation.runs.run_cache import read_run_csv
from evaluation.runs.run_spec import RunSpec
from evaluation.shared.metrics import body_weight_n

BANDS_M_PER_S = ((1.0, 5.0), (6.0, 9.0), (10.0, 15.0))


def read_logs(folder: Path) -> dict[str, dict[str, np.ndarray]]:
    """Per policy, the measured hops of every seed's log in ``folder/logs`` (``PROFILE__POLICY__seedN.csv``,
    read by the evaluation's own reader) as float columns."""
    by_policy: dict[str, list[dict[str, np.ndarray]]] = {}
    for path in sorted((folder / "logs").glob("*.csv")):
        log = read_run_csv(RunSpec.from_key(path.stem), path)
        by_policy.setdefault(log.spec.policy, []).append(log.columns)
    logs = {}
    for policy, runs in by_policy.items():
        columns = {key: np.concatenate([run[key] for run in runs]) for key in runs[0]}
        # A hop with a peak after the landing transient (a stance shorter than it has none), measured to the apex.
        measured = np.isfinite(columns["cost_of_transport"]) & (columns["peak_grf_body_weights"] > 0)
        logs[policy] = {key: values[measured] for key, values in columns.items()}
    return logs


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("report", type=Path, help="the folder `slip-bench run` wrote (e.g. reports)")
    parser.add_argument("--profile", default="ultra")
    args = parser.parse_args()
    folder = args.report / f"evaluation-{args.profile}"
    if not (folder / "logs").is_dir():
        raise SystemExit(f"no per-hop logs in {folder}: run `slip-bench run --out {args.report}` first")
    logs = read_logs(folder)
    counts = ", ".join(f"{policy} {columns['hop'].size} hops" for policy, columns in logs.items())
    print(f"{folder}: {counts}\n")
    print("stance-mean GRF (BW) against m g T_hop / T_stance (BW), all hops:")
    for policy, c in logs.items():
        mean_bw, balance_bw = c["mean_vertical_grf_n"] / body_weight_n(c), c["hop_duration_s"] / c["stance_time"]
        fit = stats.linregress(balance_bw, mean_bw)
        rho = stats.spearmanr(c["stance_time"], mean_bw).statistic
        print(f"  {policy:>13}: slope {fit.slope:.4f}, intercept {fit.intercept:+.4f} BW, R^2 {fit.rvalue**2:.5f}; "
              f"stance {1e3 * c['stance_time'].min():.0f}-{1e3 * c['stance_time'].max():.0f} ms, mean GRF "
              f"{mean_bw.min():.1f}-{mean_bw.max():.1f} BW, Spearman(stance time, mean GRF) {rho:+.3f}")
    reference = logs.get("tmm")

    def band_figures(c: dict[str, np.ndarray], low: float, high: float) -> tuple[float, float, float]:
        band = (c["target_speed"] >= low) & (c["target_speed"] <= high)
        error = c["forward_speed"][band] - c["target_speed"][band]
        return (float(np.median(c["peak_grf_body_weights"][band])), float(np.median(c["cost_of_transport"][band])),
                float(np.sqrt(np.mean(error**2))))

    for low, high in BANDS_M_PER_S:
        print(f"\ntargets {low:g}-{high:g} m/s: median peak GRF (BW), median cost of transport, speed RMSE (m/s)")
        for policy, c in logs.items():
            peak, cost, rmse = band_figures(c, low, high)
            line = f"  {policy:>13}: peak {peak:6.2f}, CoT {cost:.3f}, RMSE {rmse:.3f}"
            if reference is not None and policy != "tmm":
                ref_peak, ref_cost, ref_rmse = band_figures(reference, low, high)
                line += (f"   (x TMM: peak {peak / ref_peak:.3f}, CoT {cost / ref_cost:.3f}, "
                         f"RMSE {rmse / ref_rmse:.3f})")
            print(line)


if __name__ == "__main__":
    main()
