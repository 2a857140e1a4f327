"""``slip-bench``: the project's command line.

Each subcommand lives in the module that owns its work; that module exposes
``configure_parser(parser: argparse.ArgumentParser) -> None`` and ``run(args) -> int``. Modules are
imported only when their subcommand runs, so ``slip-bench stiffness`` does not pay for torch.
Bad input (a broken config, an unknown name, a missing file, an output path the tool may not write)
ends with a one-line error naming the problem and exit code 2; a failure of the system (a full disk,
an I/O error) with a one-line error and exit code 1; Ctrl-C with exit code 130, after the command kept
what it finished (``evaluate --resume`` continues).
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence

#: subcommand -> (module, one-line help)
SUBCOMMANDS: dict[str, tuple[str, str]] = {
    "stiffness": ("evaluation.study.study", "the paper's numerical stiffness study (Figures 5 and 6)"),
    "build-table": ("evaluation.build_table", "rebuild the tabulated exact stiffness (slip_model/data/*.npz)"),
    "evaluate": ("evaluation.runs.evaluate", "run policies on speed profiles and write a report"),
    "sweep": ("evaluation.sweep.sweep", "robustness maps: policies x speeds x robot parameters, local or on Ray"),
    "robustness": ("evaluation.robustness.robustness",
                   "disturbances (ground, pushes, sensing noise, spring error) x policies x speeds, local or Ray"),
    "run": ("evaluation.run_all", "the main job: stiffness study + evaluation into one report"),
    "train": ("agents.train_cli", "train a learner (PPO residual by default); --seeds N, local or on Ray"),
    "rl-benchmark": ("evaluation.rl_benchmark.rl_benchmark",
                     "learners x seeds against TMM: IQM with bootstrap CIs, learning curves (rliable)"),
    "video": ("evaluation.video", "save a video or GIF of a policy running the hopper"),
}


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="slip-bench", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name, (module_name, help_text) in SUBCOMMANDS.items():
        sub_parser = sub.add_parser(name, help=help_text, description=help_text)
        sub_parser.set_defaults(_module=module_name)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    parser = build_parser()
    # Parse the command first, then let its module add its own options and parse again.
    known, _ = parser.parse_known_args(argv[:1] or ["--help"])
    module = importlib.import_module(known._module)
    sub_parser = argparse.ArgumentParser(
        prog=f"slip-bench {known.command}", description=SUBCOMMANDS[known.command][1]
    )
    module.configure_parser(sub_parser)
    args = sub_parser.parse_args(argv[1:])
    try:
        return int(module.run(args) or 0)
    except ValueError as exc:  # ConfigError and every bad-input error of the project are ValueErrors
        print(f"slip-bench {known.command}: error: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:
        print(f"slip-bench {known.command}: error: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print(f"slip-bench {known.command}: interrupted; finished work is kept (rerun with --resume)",
              file=sys.stderr)
        return 130


if __name__ == "__main__":
    raise SystemExit(main())
