"""The command line every grid job shares (``slip-bench sweep``, ``slip-bench robustness``): config, backend,
workers, output folder, resume and force, model and progress, then ``SECTION.KEY=VALUE`` overrides."""

from __future__ import annotations

import argparse
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from evaluation.shared.grid_job import GridOutcome
from slip_common.config import add_override_argument, parse_overrides


def add_grid_job_arguments(
    parser: argparse.ArgumentParser, *, job: str, default_config: Path, default_out: Path, sections: Sequence[str]
) -> None:
    """The grid job ``job``'s flags on ``parser`` (its YAML ``default_config``, its report ``default_out``)."""
    parser.add_argument("--config", type=Path, default=None, help=f"{job} YAML (default: {default_config})")
    parser.add_argument("--backend", choices=("local", "ray"), default=None, help="where cells run (default: config)")
    parser.add_argument("--ray-address", default=None,
                        help="a running Ray cluster (auto, HOST:6379, ray://HOST:10001); implies --backend ray")
    parser.add_argument("--workers", type=int, default=None,
                        help="local processes, or CPUs of the Ray instance started here (default: config)")
    parser.add_argument("--out", type=Path, default=default_out, help=f"report folder (default: {default_out})")
    parser.add_argument("--resume", action="store_true", help=f"reuse the finished cells of an interrupted {job}")
    parser.add_argument("--force", action="store_true", help="replace a previous slip-bench report at --out")
    parser.add_argument("--model", type=Path, default=None,
                        help="the learned policies' model zip (default: each one's shipped model)")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    add_override_argument(parser, tuple(sections))


def chosen_backend(args: argparse.Namespace) -> str | None:
    """``--backend``, or ``ray`` when only ``--ray-address`` was given, or None (the config's)."""
    return args.backend or ("ray" if args.ray_address else None)


def config_from_args(
    args: argparse.Namespace,
    default_config: Path | None,
    load_file: Callable[[Path | None, dict[str, Any]], Any],
    with_overrides: Callable[..., Any],
) -> Any:
    """The job's config: ``--config`` (else ``default_config``) with the overrides, then the backend flags.

    ``load_file(path, overrides)`` and ``with_overrides(config, backend=..., ray_address=..., workers=...)``
    are the job's own; each raises :class:`slip_common.config.ConfigError` naming the file or the flag.
    """
    path = args.config if args.config is not None else default_config
    config = load_file(path, parse_overrides(args.overrides))
    return with_overrides(config, backend=chosen_backend(args), ray_address=args.ray_address, workers=args.workers)


def finished_line(outcome: GridOutcome) -> str:
    """The line a grid command prints when its report is written (cells, how many ran here, time, backend)."""
    return (f"wrote {outcome.out_dir / 'summary.md'} ({len(outcome.rows)} cells, {outcome.computed} run here, "
            f"{outcome.elapsed_s:.0f} s on {outcome.backend})\n")
