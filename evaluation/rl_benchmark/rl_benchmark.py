"""``slip-bench rl-benchmark``: learners x seeds trained, evaluated against TMM, summarised with rliable.

Steps: train every learner's seeds (:func:`agents.multi_seed.train_seeds`, on the local or Ray backend);
evaluate each finished run's best-on-validation model (``best/best_model.zip``) and TMM on the test
profiles x test seeds; summarise (:mod:`evaluation.rl_benchmark.summary`) and write the report.

Folders: the report at ``--out`` (``report.md``, ``rl_benchmark.json``, ``learning_curves.png``,
``ratios.png``) is written whole or not at all (:func:`slip_common.atomic_io.atomic_directory`); the
training runs and the cached test episodes go to ``<out>.training/`` beside it (the tool's, marked) and
stay there: they hold the models the report's numbers come from. Without ``--resume`` that folder
must not exist yet; with ``--resume`` finished runs and episodes are reused (a run or episode is reused
only if everything that determines it is unchanged), killed runs resume from their last checkpoint,
and a previous report of this benchmark at ``--out`` is replaced. Models are loaded only from that
folder, which this tool created and trained them into (an SB3 zip may carry pickled code), and the shipped
model placed in its learner's spread (``place_shipped``), checked by its hash.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import time
import zipfile
from pathlib import Path
from typing import Any

from agents.config import ResidualTrainingConfig, load_training_config, zip_config
from agents.multi_seed import seed_runs, train_seeds
from agents.residual_policy import SHIPPED_MODELS, check_shipped_model, shipped_model_path
from evaluation.rl_benchmark.benchmark_config import BenchmarkConfig, learner_config_path, load_benchmark_config
from evaluation.rl_benchmark.episodes import EpisodeCache, EpisodeResult, EpisodeTask
from evaluation.rl_benchmark.plots import plot_learning_curves, plot_ratios
from evaluation.rl_benchmark.report import markdown_report
from evaluation.rl_benchmark.statistics import METHOD
from evaluation.rl_benchmark.summary import TrainedRun, oracle_summary, ratio_matrix, shipped_placement, summarise
from evaluation.rl_benchmark.training_runs import (
    _claim_training_dir,
    _evaluate,
    _trained_runs,
    training_dir_for,
)
from slip_common.atomic_io import (
    OutputError,
    atomic_directory,
    atomic_write_text,
    check_output_dir,
    is_report,
)
from slip_common.config import ConfigError, default_config_path
from slip_common.task_backends import make_backend

DEFAULT_CONFIG = default_config_path("rl_benchmark.yaml")
#: The robust track's config (``--robust``): :mod:`evaluation.rl_benchmark.robust_track`.
ROBUST_CONFIG = default_config_path("rl_benchmark_robust.yaml")
#: The registry name of the oracle the headroom is measured against (:mod:`baselines.predictive_sampling`).
ORACLE = "predictive-sampling"


def learner_training_config(benchmark: BenchmarkConfig, benchmark_path: Path, learner: str) -> ResidualTrainingConfig:
    """``learner``'s training config with the benchmark's budget, evaluation points and safety-net wall time."""
    path = learner_config_path(benchmark_path, learner)
    if not path.is_file():
        raise ConfigError(f"{benchmark_path}: learner {learner!r} needs its training config {path}")
    config = load_training_config(path)
    if config.learner.name != learner:
        raise ConfigError(f"{path}: its learner section trains {config.learner.name!r}, not {learner!r}")
    every = benchmark.eval_every_steps
    return dataclasses.replace(
        config,
        ppo=dataclasses.replace(config.ppo, total_timesteps=benchmark.total_timesteps),
        training=dataclasses.replace(config.training, eval_every_steps=every, checkpoint_every_steps=every,
                                     max_wall_time_s=benchmark.max_wall_time_s),
    )


def shipped_learners(benchmark: BenchmarkConfig, trained: dict[str, list[TrainedRun]]) -> dict[str, Any]:
    """The learners whose shipped model is placed in their spread (``place_shipped``): (its recorded config, the
    hops it was trained for)."""
    if not benchmark.place_shipped:
        return {}
    shipped = {}
    for name in benchmark.learners:
        if name in SHIPPED_MODELS and trained[name]:
            path = shipped_model_path(name)
            check_shipped_model(path, name)  # before anything reads it
            config = zip_config(path) or load_training_config(path.with_suffix(".yaml"))
            with zipfile.ZipFile(path) as archive:  # SB3's "data" member is JSON: read without unpickling
                hops = int(json.loads(archive.read("data"))["num_timesteps"])
            shipped[name] = (config, hops)
    return shipped


def run_benchmark(benchmark: BenchmarkConfig, benchmark_path: Path, out_dir: Path, *, resume: bool = False,
                  quick: bool = False) -> dict[str, Any]:
    """Train, evaluate and write the report (see the module doc); returns the report's JSON content."""
    if is_report(out_dir) and not resume:
        raise OutputError(f"--out {out_dir} holds a previous slip-bench report; pass --resume to reuse its training "
                          "runs and replace it, or choose another --out")
    out_dir = check_output_dir(out_dir, force=resume)
    configs = {name: learner_training_config(benchmark, benchmark_path, name) for name in benchmark.learners}
    eval_seeds = {config.training.eval_seed for config in configs.values()}
    eval_profiles = {config.training.eval_profile for config in configs.values()}
    if len(eval_seeds) != 1 or eval_profiles != {"validation"}:
        raise ConfigError("every learner must select its model on the validation profile with one eval_seed")
    eval_seed = eval_seeds.pop()
    training_dir = _claim_training_dir(training_dir_for(out_dir), resume)
    n_envs = max(config.ppo.n_envs for config in configs.values())
    # workers: runs at a time; on a local Ray instance that is workers x n_envs CPUs (a run is a task of n_envs).
    train_workers = benchmark.workers * (n_envs if benchmark.backend == "ray" else 1)
    train_backend = make_backend(benchmark.backend, workers=train_workers, ray_address=benchmark.ray_address,
                                 isolated=True, cpus_per_task=n_envs)
    runs = {name: seed_runs(config, training_dir / name, benchmark.seeds) for name, config in configs.items()}
    started = time.perf_counter()
    all_outcomes = train_seeds([run for name in benchmark.learners for run in runs[name]], train_backend)
    training_s = time.perf_counter() - started
    outcomes = {name: all_outcomes[i * benchmark.seeds:(i + 1) * benchmark.seeds]
                for i, name in enumerate(benchmark.learners)}
    trained = {name: _trained_runs(name, outcomes[name], training_dir) for name in benchmark.learners}

    tasks = [EpisodeTask("tmm", None, p, s) for p in benchmark.profiles for s in benchmark.test_seeds]
    tasks.append(EpisodeTask("tmm", None, "validation", eval_seed))
    tasks += [EpisodeTask(ORACLE, None, p, s, action_set=a) for a in benchmark.oracle_action_sets
              for p in benchmark.profiles for s in benchmark.test_seeds]
    if benchmark.oracle_action_sets:
        tasks += [EpisodeTask(name, None, p, s) for name in benchmark.analytic_policies
                  for p in benchmark.profiles for s in benchmark.test_seeds]
    for name in benchmark.learners:
        tasks += [EpisodeTask(name, run.model_path, p, s) for run in trained[name]
                  for p in benchmark.profiles for s in benchmark.test_seeds]
    shipped = shipped_learners(benchmark, trained)
    tasks += [EpisodeTask(name, None, p, s)
              for name in shipped for p in benchmark.profiles for s in benchmark.test_seeds]
    eval_backend = make_backend(benchmark.backend, workers=benchmark.workers * n_envs,
                                ray_address=benchmark.ray_address)
    started = time.perf_counter()
    results = _evaluate(tasks, EpisodeCache(training_dir / "test_episodes.json"), eval_backend)
    evaluation_s = time.perf_counter() - started
    by_task = {dataclasses.astuple(t): results[t.fingerprint()] for t in tasks}  # fingerprints: cached digests

    def result(policy: str, model: str | None, profile: str, seed: int, action_set: str | None = None) -> EpisodeResult:
        return by_task[(policy, model, profile, seed, action_set, ())]

    validation = result("tmm", None, "validation", eval_seed)
    tmm_episodes = {(p, s): result("tmm", None, p, s) for p in benchmark.profiles for s in benchmark.test_seeds}
    tmm_test = {key: episode.speed_rmse_m_per_s for key, episode in tmm_episodes.items()}
    test_rmse, test_fell, test_cost = {}, {}, {}
    for name in benchmark.learners:
        for run in trained[name]:
            for p in benchmark.profiles:
                for s in benchmark.test_seeds:
                    episode = result(name, run.model_path, p, s)
                    test_rmse[(run.run_dir, p, s)] = episode.speed_rmse_m_per_s
                    test_fell[(run.run_dir, p, s)] = episode.fell
                    test_cost[(run.run_dir, p, s)] = episode.cost_of_transport
    summary = summarise(
        benchmark.learners, trained, test_rmse, test_fell, tmm_test,
        (validation.speed_rmse_m_per_s, validation.hops), benchmark.profiles, benchmark.test_seeds,
        benchmark.total_timesteps, benchmark.bootstrap_samples, benchmark.bootstrap_seed,
        test_cost=test_cost,
        tmm_cost={key: episode.cost_of_transport for key, episode in tmm_episodes.items()},
    )
    if benchmark.oracle_action_sets:
        oracle_episodes = {(a, p, s): result(ORACLE, None, p, s, a) for a in benchmark.oracle_action_sets
                           for p in benchmark.profiles for s in benchmark.test_seeds}
        oracle_test = {key: (episode.speed_rmse_m_per_s, episode.fell) for key, episode in oracle_episodes.items()}
        # The analytic policies and the shipped models as one-run entries beside the learners' runs.
        single = {**{name: name for name in ("tmm", *benchmark.analytic_policies)},
                  **{f"{name} (shipped)": name for name in shipped}}
        single_runs = {label: [TrainedRun(name, 0, f"single:{label}", "", {})] for label, name in single.items()}
        single_rmse = {(f"single:{label}", p, s): result(name, None, p, s).speed_rmse_m_per_s
                       for label, name in single.items() for p in benchmark.profiles for s in benchmark.test_seeds}
        summary["oracle"] = oracle_summary(
            {**single_runs, **trained}, {**test_rmse, **single_rmse}, tmm_test, oracle_test,
            benchmark.oracle_action_sets, benchmark.profiles, benchmark.test_seeds,
            benchmark.bootstrap_samples, benchmark.bootstrap_seed)
    summary["shipped"] = {
        name: {
            "model": str(shipped_model_path(name)),
            "trained_hops": shipped[name][1],
            "seed": shipped[name][0].ppo.seed,
            "profiles": {p: shipped_placement(
                summary["learners"][name]["profiles"][p]["per_run_ratio"],
                ratio_matrix([[result(name, None, p, s).speed_rmse_m_per_s for s in benchmark.test_seeds]],
                             [tmm_test[(p, s)] for s in benchmark.test_seeds])[0])
                for p in benchmark.profiles},
        }
        for name in shipped
    }
    summary.update({
        "config": {**dataclasses.asdict(benchmark), "file": str(benchmark_path), "quick": quick},
        "method": {"statistics": METHOD, "bootstrap_samples": benchmark.bootstrap_samples,
                   "bootstrap_seed": benchmark.bootstrap_seed, "confidence": 0.95},
        "budget_hops": benchmark.total_timesteps,
        "training_folder": str(training_dir),
        "runs": {name: [dataclasses.asdict(o) for o in outcomes[name]] for name in benchmark.learners},
        "backend": {"training": train_backend.describe(), "evaluation": eval_backend.describe()},
        "wall_time_s": {"training": round(training_s, 1), "evaluation": round(evaluation_s, 1)},
    })
    with atomic_directory(out_dir, force=resume) as staging:
        atomic_write_text(staging / "rl_benchmark.json", json.dumps(summary, indent=1, default=float) + "\n")
        plot_learning_curves(summary, staging / "learning_curves.png")
        plot_ratios(summary, list(benchmark.profiles), staging / "ratios.png")
        atomic_write_text(staging / "report.md", markdown_report(summary, list(benchmark.profiles)))
    return summary


def configure_parser(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--config", type=Path, default=None, help=f"benchmark YAML (default: {DEFAULT_CONFIG})")
    parser.add_argument("--quick", action="store_true", help="the config's quick section: 2 seeds, a small budget")
    parser.add_argument("--robust", action="store_true",
                        help=f"the robust track (--config {ROBUST_CONFIG}; any config with a robust_track section is "
                             "one): learners trained under randomisation, held-out disturbance tests")
    parser.add_argument("--backend", choices=("local", "ray"), default=None, help="override the config's backend")
    parser.add_argument("--ray-address", default=None, help="Ray cluster to join (private network only)")
    parser.add_argument("--workers", type=int, default=None,
                        help="training runs at a time (a local Ray instance gets workers x ppo.n_envs CPUs)")
    parser.add_argument("--out", type=Path, default=None,
                        help="report folder (default: reports/rl-benchmark, or reports/rl-benchmark-quick)")
    parser.add_argument("--resume", action="store_true",
                        help="reuse the finished runs and episodes in <out>.training and replace the report")


def _is_robust_track(path: Path) -> bool:
    """Whether ``path`` is a robust-track config (it has a ``robust_track`` section)."""
    from slip_common.config import load_yaml

    data = load_yaml(path)
    return isinstance(data, dict) and "robust_track" in data


def run_robust(args: argparse.Namespace, path: Path) -> int:
    """The robust track's command (:mod:`evaluation.rl_benchmark.robust_track`)."""
    from evaluation.rl_benchmark.robust_config import load_robust_track, with_track_values
    from evaluation.rl_benchmark.robust_report import condition_table
    from evaluation.rl_benchmark.robust_track import run_robust_track

    config = load_robust_track(path, quick=args.quick)
    overrides = {key: value for key, value in (("backend", args.backend), ("ray_address", args.ray_address),
                                               ("workers", args.workers)) if value is not None}
    if overrides:
        config = with_track_values(config, **overrides)
    default_out = Path("reports") / ("rl-benchmark-robust-quick" if args.quick else "rl-benchmark-robust")
    out = args.out if args.out is not None else default_out
    started = time.perf_counter()
    summary = run_robust_track(config, out, resume=args.resume, quick=args.quick)
    print(f"wrote {out / 'report.md'} in {time.perf_counter() - started:.0f} s\n")
    print(condition_table(summary, only_top=True))
    return 0


def run(args: argparse.Namespace) -> int:
    if args.robust:
        if args.config is not None and not _is_robust_track(args.config):
            raise ConfigError(f"--robust runs a robust-track config; {args.config} has no robust_track section")
        return run_robust(args, args.config if args.config is not None else ROBUST_CONFIG)
    path = args.config if args.config is not None else DEFAULT_CONFIG
    if _is_robust_track(Path(path)):
        return run_robust(args, Path(path))
    benchmark = load_benchmark_config(path, quick=args.quick)
    overrides = {key: value for key, value in (("backend", args.backend), ("ray_address", args.ray_address),
                                               ("workers", args.workers)) if value is not None}
    if overrides:
        benchmark = dataclasses.replace(benchmark, **overrides)
    default_out = Path("reports") / ("rl-benchmark-quick" if args.quick else "rl-benchmark")
    out = args.out if args.out is not None else default_out
    started = time.perf_counter()
    summary = run_benchmark(benchmark, Path(path), out, resume=args.resume, quick=args.quick)
    print(f"wrote {out / 'report.md'} in {time.perf_counter() - started:.0f} s\n")
    print(markdown_report(summary, list(benchmark.profiles)).split("\n## ", 2)[1].split("\n", 1)[1])
    return 0
