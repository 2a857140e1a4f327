"""A user's files are never lost, reports are whole at every instant, cached runs are never stale."""

import os
import signal
import stat
from pathlib import Path

import numpy as np
import pytest

from evaluation.runs.run_cache import read_run_csv
from evaluation.runs.run_spec import RunLog, make_specs
from evaluation.runs.runner import run_all
from evaluation.shared.episode import LOG_COLUMNS
from slip_bench.cli import main
from slip_common import atomic_io
from slip_common.atomic_io import REPORT_MARKER, OutputError, atomic_directory, is_report

EVALUATE = ["evaluate", "--policies", "raibert", "--profile", "low", "--seeds", "1", "--workers", "1",
            "--no-progress"]


def fake_execute(spec):
    columns = {name: np.full(3, float(spec.seed)) for name in LOG_COLUMNS}
    return RunLog(spec, columns, None)


def test_evaluate_refuses_a_folder_of_the_user(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    mine = tmp_path / "mydata"
    mine.mkdir()
    (mine / "thesis.tex").write_text("years of work")
    for extra in ([], ["--force"]):
        assert main([*EVALUATE, "--out", str(mine), *extra]) == 2
        assert "did not write" in capsys.readouterr().err
    assert [p.name for p in mine.iterdir()] == ["thesis.tex"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["mydata"]  # no cache, no staging, no .old


def test_evaluate_refuses_a_file_of_the_user(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    mine = tmp_path / "notes.txt"
    mine.write_text("mine")
    assert main([*EVALUATE, "--out", str(mine), "--force"]) == 2
    assert "existing file" in capsys.readouterr().err
    assert mine.read_text() == "mine"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["notes.txt"]


@pytest.mark.slow
def test_a_previous_report_is_replaced_only_with_force(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "eval"
    assert main([*EVALUATE, "--out", str(out)]) == 0
    assert is_report(out)
    mode = stat.S_IMODE(out.stat().st_mode)
    assert mode == 0o777 & ~atomic_io._umask(), f"report folder mode {oct(mode)}"
    assert stat.S_IMODE((out / "report.md").stat().st_mode) == 0o666 & ~atomic_io._umask()
    assert main([*EVALUATE, "--out", str(out)]) == 2
    assert "--force" in capsys.readouterr().err
    assert main([*EVALUATE, "--out", str(out), "--force"]) == 0
    assert sorted(p.name for p in tmp_path.iterdir()) == ["eval"]


@pytest.mark.parametrize("out", ["/proc/x", "..", "."])
def test_unwritable_or_nameless_out_is_a_one_line_error(out: str, capsys: pytest.CaptureFixture[str]) -> None:
    assert main([*EVALUATE, "--out", out]) == 2
    err = capsys.readouterr().err
    assert err.startswith("slip-bench evaluate: error: ") and err.count("\n") == 1
    assert repr(out) in err or "/proc" in err  # names the path it could not write


def test_the_swap_leaves_a_whole_report_at_every_instant(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    target = tmp_path / "report"
    with atomic_directory(target) as staging:
        (staging / "a.txt").write_text("old")
    renames: list[tuple[str, str]] = []
    real_rename = os.rename

    def watching_rename(src, dst):
        renames.append((str(src), str(dst)))
        real_rename(src, dst)
        assert is_report(target), "the target named no whole report after a rename"

    monkeypatch.setattr(atomic_io.os, "rename", watching_rename)
    with atomic_directory(target, force=True) as staging:
        (staging / "a.txt").write_text("new")
    assert (target / "a.txt").read_text() == "new"
    if atomic_io._exchange(tmp_path, tmp_path):  # where the exchange works, the old report is never renamed away
        assert renames == []
    assert sorted(p.name for p in tmp_path.iterdir()) == ["report"]


def test_the_fallback_swap_recovers_from_an_interrupt(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    target = tmp_path / "report"
    with atomic_directory(target) as staging:
        (staging / "a.txt").write_text("old")
    monkeypatch.setattr(atomic_io, "_exchange", lambda a, b: False)
    real_rename = os.rename
    calls = []

    def interrupted_rename(src, dst):
        calls.append(dst)
        if len(calls) == 2:  # killed between renaming the old report aside and the new one in
            raise KeyboardInterrupt
        real_rename(src, dst)

    monkeypatch.setattr(atomic_io.os, "rename", interrupted_rename)
    monkeypatch.setattr(atomic_io, "_pid_alive", lambda pid: False)  # as after the process died
    with pytest.raises(KeyboardInterrupt), atomic_directory(target, force=True) as staging:
        (staging / "a.txt").write_text("new")
    monkeypatch.setattr(atomic_io.os, "rename", real_rename)
    assert not target.exists()
    atomic_io.check_output_dir(target, force=True)  # the next run puts the old report back first
    assert (target / "a.txt").read_text() == "old"


def test_staging_folders_of_killed_writers_are_cleaned(tmp_path: Path) -> None:
    target = tmp_path / "report"
    dead = tmp_path / ".report.writing-999999999-abc"  # no such process
    dead.mkdir()
    (dead / "half.png").write_bytes(b"x")
    alive = tmp_path / f".report.writing-{os.getppid()}-abc"  # a live writer's: left alone
    alive.mkdir()
    legacy = tmp_path / ".report.old-xyz"  # an old version's aside copy may hold a user's file: kept
    legacy.mkdir()
    with atomic_directory(target) as staging:
        (staging / "a.txt").write_text("x")
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(["report", alive.name, legacy.name])


def test_a_changed_config_on_resume_recomputes(tmp_path: Path) -> None:
    from baselines.policies import load_policy_config

    gains = tmp_path / "gains.yaml"
    gains.write_text("policy:\n  kp_m_per_m_per_s: 0.08\n")
    specs = make_specs(["tmm"], "low", [0], gains=load_policy_config(gains))
    run_all(specs, tmp_path / "cache", workers=1, progress=False, execute=fake_execute)
    executed = []

    def counting(spec):
        executed.append(spec)
        return fake_execute(spec)

    run_all(make_specs(["tmm"], "low", [0], gains=load_policy_config(gains)), tmp_path / "cache", workers=1,
            progress=False, execute=counting)
    assert executed == []  # unchanged: reused
    gains.write_text("policy:\n  kp_m_per_m_per_s: 0.2\n")
    changed = make_specs(["tmm"], "low", [0], gains=load_policy_config(gains))
    assert changed[0].fingerprint != specs[0].fingerprint
    run_all(changed, tmp_path / "cache", workers=1, progress=False, execute=counting)
    assert [s.fingerprint for s in executed] == [changed[0].fingerprint]
    assert read_run_csv(changed[0], tmp_path / "cache" / f"{changed[0].key}.csv").spec == changed[0]


def test_fingerprint_covers_model_env_seed_and_profile(tmp_path: Path) -> None:
    from agents.residual_policy import shipped_model_path

    model = tmp_path / "m.zip"
    model.write_bytes(shipped_model_path().read_bytes())
    base = make_specs(["ppo-residual"], "low", [0], model_path=str(model))[0].fingerprint
    assert make_specs(["ppo-residual"], "low", [0], model_path=str(model))[0].fingerprint == base
    variants = [
        make_specs(["ppo-residual"], "low", [1], model_path=str(model)),
        make_specs(["ppo-residual"], "paper", [0], model_path=str(model)),
        make_specs(["ppo-residual"], "low", [0], env_kwargs={"mass_kg": 31.0}, model_path=str(model)),
    ]
    assert all(v[0].fingerprint != base for v in variants)
    model.write_bytes(model.read_bytes() + b"\0")  # another model file
    assert make_specs(["ppo-residual"], "low", [0], model_path=str(model))[0].fingerprint != base


def _interrupting_execute(spec):
    """Seed 0 finishes; seed 1 waits for seed 0's log, then presses Ctrl-C on the parent and keeps running."""
    import time

    Path(os.environ["SLIP_TEST_PIDS"], str(os.getpid())).write_text("")
    if spec.seed == 1:
        cache = Path(os.environ["SLIP_TEST_CACHE"])
        while not (cache / "low__raibert__seed0.csv").exists():
            time.sleep(0.01)
        os.kill(os.getppid(), signal.SIGINT)
        time.sleep(60)  # a long run: the parent must not wait for it
    return fake_execute(spec)


def test_ctrl_c_stops_workers_and_keeps_finished_runs(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    cache, pids = tmp_path / "cache", tmp_path / "pids"
    pids.mkdir()
    monkeypatch.setenv("SLIP_TEST_CACHE", str(cache))
    monkeypatch.setenv("SLIP_TEST_PIDS", str(pids))
    specs = make_specs(["raibert"], "low", [0, 1])
    # Python's own Ctrl-C handler, whatever this process inherited (a shell's `cmd &` starts it ignoring SIGINT).
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        with pytest.raises(KeyboardInterrupt):
            run_all(specs, cache, workers=2, progress=False, execute=_interrupting_execute)
    finally:
        signal.signal(signal.SIGINT, previous)
    assert (cache / "low__raibert__seed0.csv").is_file(), "a finished run was thrown away"
    assert not (cache / "low__raibert__seed1.csv").exists()
    for pid in (int(p.name) for p in pids.iterdir()):  # the workers are gone, not left running
        with pytest.raises(ProcessLookupError):
            os.kill(pid, 0)
    done = []
    run_all(specs, cache, workers=1, progress=False, execute=lambda s: done.append(s.seed) or fake_execute(s))
    assert done == [1]  # the resume redoes only the unfinished run


def test_a_failed_evaluation_leaves_no_empty_cache(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    import evaluation.runs.evaluate as commands

    def failing(*args, **kwargs):
        raise RuntimeError("worker crashed")

    monkeypatch.setattr(commands, "run_all", failing)
    with pytest.raises(RuntimeError):
        commands.evaluate(commands.EvaluationConfig(policies=("raibert",), profile="low", seeds=1),
                          tmp_path / "out", progress=False)
    assert list(tmp_path.iterdir()) == []


def test_a_foreign_cache_folder_is_not_removed(tmp_path: Path) -> None:
    from evaluation.shared.work_dirs import remove_cache

    cache = tmp_path / ".out.runs"
    cache.mkdir()
    (cache / "mine.csv").write_text("x")
    with pytest.raises(OutputError, match="not a slip-bench run cache"):
        remove_cache(cache)
    assert (cache / "mine.csv").exists()
    (cache / REPORT_MARKER).write_text("{}")
    remove_cache(cache)
    assert not cache.exists()


@pytest.mark.parametrize("command", ["evaluate", "stiffness"])
def test_a_misspelt_yaml_section_is_an_error(tmp_path: Path, command: str, capsys) -> None:
    config = tmp_path / "c.yaml"
    config.write_text("evaluaton:\n  seeds: 1\n")
    assert main([command, "--config", str(config), "--out", str(tmp_path / "out"), "--no-progress"]) == 2
    assert "unknown section(s) 'evaluaton'" in capsys.readouterr().err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["c.yaml"]


def test_a_model_that_is_not_a_zip_is_named(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    model = tmp_path / "model.zip"
    model.write_text("not a zip")
    assert main([*EVALUATE, "--policies", "ppo-residual", "--model", str(model), "--out", str(tmp_path / "o")]) == 2
    assert f"{model} is not a model zip" in capsys.readouterr().err


@pytest.mark.parametrize(("extra", "message"), [
    (["--hops", "-1"], "--hops must be"),
    (["--out", "run.avi"], ".gif or .mp4"),
    (["--target-speed", "1e300"], "--target-speed must be"),
    (["--width", "0"], "--width must be"),
])
def test_video_bad_arguments_are_one_line_errors(extra: list[str], message: str, tmp_path: Path, capsys) -> None:
    argv = ["video", "--out", str(tmp_path / "v.gif"), *extra]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1
    assert list(tmp_path.iterdir()) == []


def test_run_refuses_a_folder_of_the_user(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    (tmp_path / "keep.txt").write_text("mine")
    assert main(["run", "--out", str(tmp_path), "--no-progress"]) == 2
    assert "did not write" in capsys.readouterr().err
    assert [p.name for p in tmp_path.iterdir()] == ["keep.txt"]
