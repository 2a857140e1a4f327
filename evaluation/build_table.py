"""``slip-bench build-table``: rebuild the tabulated exact stiffness (:mod:`slip_model.table`) atomically."""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from slip_common.atomic_io import atomic_file
from slip_model.table import DEFAULT_TABLE_PATH, build_table, load_table


def configure_parser(parser: argparse.ArgumentParser) -> None:
    """Add the ``build-table`` subcommand's options."""
    parser.add_argument("--out", type=Path, default=DEFAULT_TABLE_PATH,
                        help="output .npz (default: the package's slip_model/data/stiffness_table.npz)")


def run(args: argparse.Namespace) -> int:
    """Build the table from parsed arguments; returns the exit status."""
    started = time.perf_counter()
    with atomic_file(args.out) as partial:  # a crash mid-build leaves the previous table in place
        build_table(partial)
    path = Path(args.out)
    load_table.cache_clear()
    table = load_table(path)
    nodes = int(np.prod(table.grid.shape))
    feasible = ", ".join(f"{name} {100 * np.mean(mask):.1f} %" for name, mask in table.feasible.items())
    print(f"stiffness table: {nodes} nodes x 2 criteria in {time.perf_counter() - started:.1f} s "
          f"(feasible: {feasible}) -> {path}")
    return 0
