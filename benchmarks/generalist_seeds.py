"""Every seed of one or more generalist trainings against TMM: the robot family page's per-seed table.

    python benchmarks/generalist_seeds.py RUNS [RUNS ...] --out DIR

Each ``RUNS`` is the ``--out`` folder of ``slip-bench train --config configs/ppo_generalist.yaml --seeds N``
(one ``seed-<seed>/`` folder per seed). For each seed's ``best/best_model.zip`` it runs, into
``DIR/<RUNS name>-<seed>/``:

- ``validation-sweep``: ``slip-bench sweep --config configs/generalist_validation_sweep.yaml --model M``
  (the seed-choosing rule of that file: fewest cells above TMM + 0.02 m/s, a fall counted as one, ties to
  the lower mean settled RMSE);
- ``sweep``: ``slip-bench sweep "sweep.policies=[tmm,ppo-generalist]" --model M`` (the shipped sweep's cells);
- ``evaluation-PROFILE``: ``slip-bench evaluate --profile PROFILE --policies tmm,ppo-generalist --seeds 3
  --model M`` for the paper, ultra and braking profiles;

then writes ``DIR/generalist.md`` (one row per seed: the table ``docs/scripts/render_results.py import
robot_family DIR`` reads) and ``DIR/generalist.json``. Rerun to continue: a report already written is not
run again, an interrupted one resumes (``--resume``). Each model zip is one the user named by naming its
folder; the shipped model is read only after its SHA-256 check, and every zip's policy weights are read with
``torch.load(weights_only=True)`` (no pickled code runs).
"""

from __future__ import annotations

import argparse
import io
import json
import sys
import zipfile
from pathlib import Path

import torch
import yaml

from agents.residual_policy import check_shipped_model, shipped_model_path
from slip_bench.cli import main as slip_bench
from slip_common.atomic_io import atomic_write_text

sys.path.insert(0, str(Path(__file__).resolve().parent))
from generalist_criteria import MARGIN_M_PER_S, check, policy_rows  # noqa: E402  (a sibling script, no package)

ROOT = Path(__file__).resolve().parents[1]
VALIDATION_SWEEP = ROOT / "configs" / "generalist_validation_sweep.yaml"
TITLE = "# Generalist seeds against TMM"
PROFILES = ("paper", "ultra", "braking")
EVALUATION_SEEDS = 3
COLUMNS = [
    "speed reward, seed",
    "best on validation (hops)",
    "validation sweep: cells over TMM + 0.02 m/s (of TMM's held), mean vs TMM",
    "chosen by the validation sweep",
    "shipped sweep: falls in TMM's held cells",
    "cells over TMM + 0.02 m/s",
    "mean settled RMSE vs TMM",
    "paper / ultra / braking speed RMSE vs TMM (seeds 0-2), falls",
]


def run_part(out: Path, report: str, command: list[str]) -> Path:
    """Run one ``slip-bench`` report into ``out`` unless ``out/report`` exists (resuming a partial one)."""
    if (out / report).is_file():
        return out
    resume = ["--resume"] if out.exists() else []
    code = slip_bench([*command, "--out", str(out), "--no-progress", *resume])
    if code != 0:
        raise SystemExit(f"slip-bench {' '.join(command)} --out {out}: exit code {code}")
    return out


def criteria(sweep_csv: Path) -> dict:
    """:func:`generalist_criteria.check` of a sweep's ppo-generalist rows against its tmm rows."""
    return check(policy_rows(sweep_csv, "tmm"), policy_rows(sweep_csv, "ppo-generalist"))


def cell_text(cell: tuple[str, ...]) -> str:
    speed, leg, mass, _seed = (float(v) for v in cell)
    return f"{speed:g} m/s, {leg:g} m, {mass:g} kg"


def policy_weights(path: Path) -> dict[str, torch.Tensor]:
    """The policy's tensors of an SB3 zip, read without unpickling code."""
    with zipfile.ZipFile(path) as archive:
        return torch.load(io.BytesIO(archive.read("policy.pth")), weights_only=True)


def same_weights(a: dict[str, torch.Tensor], b: dict[str, torch.Tensor]) -> bool:
    return a.keys() == b.keys() and all(torch.equal(a[k], b[k]) for k in a)


def seed_figures(seed_dir: Path, out: Path) -> dict:
    """Every figure of one seed's row (running what is missing)."""
    model = seed_dir / "best" / "best_model.zip"
    status = json.loads((seed_dir / "status.json").read_text()) if (seed_dir / "status.json").is_file() else {}
    if status.get("status") != "finished" or not model.is_file():
        raise ValueError(f"{seed_dir}: not a finished slip-bench train seed (status.json says "
                         f"{status.get('status', 'nothing')!r}; rerun slip-bench train --seeds to finish it)")
    config = yaml.safe_load((seed_dir / "final_model.yaml").read_text())
    best = json.loads((seed_dir / "best" / "best_score.json").read_text())
    validation = criteria(run_part(out / "validation-sweep", "summary.md",
                                   ["sweep", "--config", str(VALIDATION_SWEEP), "--model", str(model)]) / "sweep.csv")
    shipped = criteria(run_part(out / "sweep", "summary.md",
                                ["sweep", "sweep.policies=[tmm,ppo-generalist]", "--model", str(model)]) / "sweep.csv")
    ratios, falls = [], 0
    for profile in PROFILES:
        folder = run_part(out / f"evaluation-{profile}", "report.md",
                          ["evaluate", "--profile", profile, "--policies", "tmm,ppo-generalist",
                           "--seeds", str(EVALUATION_SEEDS), "--model", str(model)])
        metrics = json.loads((folder / "metrics.json").read_text())
        ratios.append(metrics["ppo-generalist"]["speed_rmse"]["mean"] / metrics["tmm"]["speed_rmse"]["mean"])
        falls += round(metrics["ppo-generalist"]["falls"]["mean"] * EVALUATION_SEEDS)
    return {
        "seed": int(config["ppo"]["seed"]),
        "speed_reward_m_per_s": float(config["training"]["reward_speed_scale_m_per_s"]),
        "best_hops": int(best["num_timesteps"]),
        "validation": validation,
        "shipped_sweep": shipped,
        "profile_ratios": ratios,
        "profile_falls": falls,
        "model": model,
    }


def choice_key(figures: dict) -> tuple[int, float]:
    """The validation sweep's seed-choosing rule (``configs/generalist_validation_sweep.yaml``)."""
    validation = figures["validation"]
    return len(validation["over_margin"]) + len(validation["fell"]), validation["mean_generalist"]


def table_row(figures: dict, chosen: bool, shipped: bool) -> list[str]:
    validation, sweep = figures["validation"], figures["shipped_sweep"]
    over = sweep["over_margin"]
    over_text = str(len(over)) + (f" ({'; '.join(cell_text(c) for c in over)})" if over else "")
    ratio = sweep["mean_generalist"] / sweep["mean_tmm"]
    label = f"{figures['speed_reward_m_per_s']:g} m/s, {figures['seed']}" + (" (shipped)" if shipped else "")
    return [
        label,
        f"{figures['best_hops']:,}",
        f"{choice_key(figures)[0]} of {validation['held_by_tmm']}, "
        f"{validation['mean_generalist'] / validation['mean_tmm']:.2f} x",
        "yes" if chosen else "no",
        f"{len(sweep['fell'])} of {sweep['held_by_tmm']}",
        over_text,
        f"{sweep['mean_generalist']:.3f} vs {sweep['mean_tmm']:.3f} m/s = {ratio:.2f} x",
        " / ".join(f"{r:.2f}" for r in figures["profile_ratios"])
        + f", falls {figures['profile_falls']} of {len(PROFILES) * EVALUATION_SEEDS}",
    ]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("runs", type=Path, nargs="+", help="slip-bench train --seeds folders (seed-*/ inside)")
    parser.add_argument("--out", type=Path, required=True, help="folder of the reports and generalist.md")
    args = parser.parse_args(argv)
    table_path = args.out / "generalist.md"
    if table_path.exists() and not table_path.read_text().startswith(TITLE):
        raise ValueError(f"--out: {table_path} exists and was not written by this script; it is not replaced")
    shipped_path = shipped_model_path("ppo-generalist")
    check_shipped_model(shipped_path, "ppo-generalist")
    shipped_weights = policy_weights(shipped_path)
    rows, records = [], []
    for runs in args.runs:
        seed_dirs = sorted(p for p in runs.glob("seed-*") if p.is_dir())
        if not seed_dirs:
            raise ValueError(f"{runs}: no seed-*/ folder (pass the --out folder of slip-bench train --seeds N)")
        seeds = [seed_figures(d, args.out / f"{runs.name}-{d.name.removeprefix('seed-')}") for d in seed_dirs]
        chosen = min(seeds, key=choice_key)
        for figures in seeds:
            is_shipped = same_weights(policy_weights(figures["model"]), shipped_weights)
            rows.append(table_row(figures, figures is chosen, is_shipped))
            records.append({"runs": str(runs), "seed": figures["seed"], "chosen": figures is chosen,
                            "shipped": is_shipped, "row": dict(zip(COLUMNS, rows[-1], strict=True))})
    lines = ["| " + " | ".join(COLUMNS) + " |", "|" + "---|" * len(COLUMNS)]
    lines += ["| " + " | ".join(row) + " |" for row in rows]
    args.out.mkdir(parents=True, exist_ok=True)
    atomic_write_text(args.out / "generalist.json", json.dumps(records, indent=1) + "\n")
    atomic_write_text(table_path, f"{TITLE} (margin {MARGIN_M_PER_S} m/s)\n\n" + "\n".join(lines) + "\n")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())
