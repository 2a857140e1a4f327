"""``slip-bench train --seeds N``: N seeds of one training config, one folder a run, on a local or Ray backend.

Seeds count from ``ppo.seed``: run ``OUT/seed-<seed>/`` is :func:`agents.train.train` of the config with
that seed, deterministic from its seed and its budget in hops (``ppo.total_timesteps``; keep
``training.max_wall_time_s`` a safety net only, as a wall-time stop depends on the machine). Each run
folder holds ``status.json`` (:data:`STATUS_FILE`): ``running``, ``finished`` or ``failed`` with the
error named.

Every start of the same command continues where the last one stopped, run by run:

- a ``finished`` run whose recorded config is the wanted one is reused untouched (never redone); one
  whose budget (``ppo.total_timesteps``) changed continues from its last checkpoint; any other change is
  a ConfigError naming the run (start a new ``--out``);
- a killed, interrupted or failed run resumes from its last checkpoint (the ``--resume`` machinery of
  :mod:`agents.train`), or starts again if it has none;
- a run that raises (its env included, in a vectorised-env worker too: :mod:`agents.env_errors`) ends
  with ``failed`` and the error in its status; the other runs go on.

The run is one task of the backend (:mod:`slip_common.task_backends`): local processes (one fresh
process a run, as a run starts its env workers) or Ray tasks of ``ppo.n_envs`` CPUs each. A Ray task
whose worker dies (killed, a lost node) is run again by Ray and resumes from the run's last checkpoint,
so nothing finished is lost. On a cluster ``OUT`` must be one shared folder, at the same path on every
node.
"""

from __future__ import annotations

import dataclasses
import json
import os
import shutil
import traceback
from pathlib import Path
from typing import Any

from agents.callbacks import RESUMABLE_CHANGES, _flat
from agents.config import ResidualTrainingConfig, dump_training_config, load_training_config
from slip_common.atomic_io import REPORT_MARKER, OutputError, atomic_write_text, claim_output_dir, is_report
from slip_common.config import ConfigError
from slip_common.task_backends import Backend

#: Each run folder's state: ``{"seed", "status", "error", "resumed_from", "num_timesteps"}`` (and ``pid``, the
#: training process, while running; ``traceback`` when failed).
STATUS_FILE = "status.json"
#: The marker kind of a multi-seed root folder (``slip_common.atomic_io.write_marker``).
ROOT_KIND = "training-seeds"


@dataclasses.dataclass(frozen=True)
class SeedRun:
    """One run of a multi-seed training: its config (as YAML, so any backend ships it) and its folder."""

    seed: int
    config_yaml: str
    run_dir: str


@dataclasses.dataclass(frozen=True)
class SeedOutcome:
    """How a run ended: ``finished`` or ``failed`` (``error`` names why); ``reused`` if nothing ran."""

    seed: int
    run_dir: str
    status: str
    error: str | None = None
    resumed_from: str | None = None
    reused: bool = False
    num_timesteps: int = 0


def seed_dir(out_dir: Path, seed: int) -> Path:
    """The folder of seed ``seed``'s run under ``out_dir``."""
    return Path(out_dir) / f"seed-{seed}"


def read_status(run_dir: Path) -> dict[str, Any] | None:
    """A run folder's :data:`STATUS_FILE` (None if it has none or it is unreadable)."""
    path = Path(run_dir) / STATUS_FILE
    try:
        return json.loads(path.read_text())
    except (OSError, json.JSONDecodeError):
        return None


def _write_status(run_dir: Path, **fields: Any) -> None:
    atomic_write_text(run_dir / STATUS_FILE, json.dumps(fields, sort_keys=True) + "\n")


def last_checkpoint(run_dir: Path) -> Path | None:
    """The checkpoint with the most steps that has its run state beside it (None if none)."""
    found = []
    for path in (Path(run_dir) / "checkpoints").glob("*_steps.zip"):
        steps = path.stem.rsplit("_", 2)[-2]
        if steps.isdigit() and path.with_suffix(".json").is_file():
            found.append((int(steps), path))
    return max(found)[1] if found else None


def _recorded_config(run_dir: Path) -> ResidualTrainingConfig | None:
    path = Path(run_dir) / "final_model.yaml"
    return load_training_config(path) if path.is_file() else None


def plan_run(config: ResidualTrainingConfig, run_dir: Path) -> str:
    """What :func:`train_seed` will do with ``run_dir``: ``reuse``, ``resume``, ``restart`` or ``new``.

    Raises ConfigError if a finished run there was trained with another config (other than its budget),
    OutputError if the folder is not a run folder the tool made.
    """
    run_dir = Path(run_dir)
    if not run_dir.exists():
        return "new"
    if not is_report(run_dir):
        raise OutputError(f"{run_dir} exists and is not a slip-bench training run; refusing to use it")
    status = read_status(run_dir) or {}
    recorded = _recorded_config(run_dir)
    if status.get("status") == "finished" and recorded is not None:
        old, new = _flat(recorded), _flat(config)
        changed = sorted(k for k in old if old[k] != new[k] and k not in RESUMABLE_CHANGES)
        if changed:
            raise ConfigError(
                f"{run_dir} was trained with another config ({', '.join(changed)} differ); "
                "a finished run is never redone: choose another --out"
            )
        if recorded.ppo.total_timesteps == config.ppo.total_timesteps:
            return "reuse"
    return "resume" if last_checkpoint(run_dir) is not None else "restart"


def train_seed(run: SeedRun) -> SeedOutcome:
    """Train (reuse, resume or restart) one run; never raises for a failed training (see the module doc).

    What a backend runs: idempotent, so a run Ray starts again after its worker died resumes.
    """
    import yaml

    from agents.train import train
    from slip_common.config import from_mapping

    config = from_mapping(ResidualTrainingConfig, yaml.safe_load(run.config_yaml), f"seed {run.seed} config")
    run_dir = Path(run.run_dir)
    try:
        plan = plan_run(config, run_dir)
    except ValueError as exc:
        return SeedOutcome(run.seed, run.run_dir, "failed", error=f"{type(exc).__name__}: {exc}")
    if plan == "reuse":
        status = read_status(run_dir) or {}
        return SeedOutcome(run.seed, run.run_dir, "finished", reused=True,
                           resumed_from=status.get("resumed_from"), num_timesteps=int(status.get("num_timesteps", 0)))
    checkpoint = last_checkpoint(run_dir) if plan == "resume" else None
    if plan == "restart":
        shutil.rmtree(run_dir)  # the tool's own run folder (marked) with no checkpoint: nothing to keep
    resumed_from = checkpoint.name if checkpoint is not None else None
    if plan == "new" or plan == "restart":
        claim_output_dir(run_dir, kind="training")
    # The pid says which process trains it (a stale "running" of a killed one is resumed like any other).
    _write_status(run_dir, seed=run.seed, status="running", error=None, resumed_from=resumed_from, num_timesteps=0,
                  pid=os.getpid())
    try:
        final = train(config, run_dir, resume=checkpoint, progress=False, force=True)
    except Exception as exc:
        error = f"{type(exc).__name__}: {exc}"
        _write_status(run_dir, seed=run.seed, status="failed", error=error, resumed_from=resumed_from,
                      num_timesteps=0, traceback=traceback.format_exc(), pid=os.getpid())
        return SeedOutcome(run.seed, run.run_dir, "failed", error=error, resumed_from=resumed_from)
    steps = _final_timesteps(final)
    _write_status(run_dir, seed=run.seed, status="finished", error=None, resumed_from=resumed_from,
                  num_timesteps=steps, pid=os.getpid())
    return SeedOutcome(run.seed, run.run_dir, "finished", resumed_from=resumed_from, num_timesteps=steps)


def _final_timesteps(final: Path) -> int:
    text = (final.parent / "training_time.txt").read_text()
    return int(text.split(",")[1].split()[0])


def claim_root(out_dir: Path) -> Path:
    """The multi-seed root: new or empty (created and marked), or one the tool made for runs before."""
    out_dir = Path(out_dir)
    marker = out_dir / REPORT_MARKER
    if is_report(out_dir):
        try:
            kind = json.loads(marker.read_text()).get("kind")
        except (OSError, json.JSONDecodeError):
            kind = None
        if kind == ROOT_KIND:
            return out_dir.resolve()
        raise OutputError(f"--out {out_dir} holds another slip-bench output ({kind}), not multi-seed training runs")
    return claim_output_dir(out_dir, kind=ROOT_KIND)


def seed_runs(config: ResidualTrainingConfig, out_dir: Path, seeds: int) -> list[SeedRun]:
    """The ``seeds`` runs of ``config`` from ``ppo.seed`` on, in ``out_dir`` (nothing is written)."""
    if seeds < 1:
        raise ConfigError(f"--seeds must be >= 1, got {seeds}")
    runs = []
    for seed in range(config.ppo.seed, config.ppo.seed + seeds):
        seeded = dataclasses.replace(config, ppo=dataclasses.replace(config.ppo, seed=seed))
        runs.append(SeedRun(seed, dump_training_config(seeded), str(seed_dir(Path(out_dir).resolve(), seed))))
    return runs


def train_seeds(runs: list[SeedRun], backend: Backend) -> list[SeedOutcome]:
    """Run every :class:`SeedRun` on ``backend`` (reused ones without a task); outcomes in the runs' order.

    The runs' parent folders are claimed as multi-seed roots (:func:`claim_root`); a ConfigError or
    OutputError of any run's folder is raised before anything runs.
    """
    import yaml

    from slip_common.config import from_mapping

    for parent in dict.fromkeys(Path(run.run_dir).parent for run in runs):
        claim_root(parent)
    outcomes: dict[str, SeedOutcome] = {}
    pending = []
    for run in runs:
        config = from_mapping(ResidualTrainingConfig, yaml.safe_load(run.config_yaml), f"seed {run.seed} config")
        if plan_run(config, Path(run.run_dir)) == "reuse":
            outcomes[run.run_dir] = train_seed(run)
        else:
            pending.append(run)

    def finish(outcome: SeedOutcome) -> None:
        outcomes[outcome.run_dir] = outcome

    backend.run(pending, train_seed, finish)
    return [outcomes[run.run_dir] for run in runs]
