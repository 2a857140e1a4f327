"""``slip-bench train --seeds N``: runs on the local and Ray backends agree, a killed run resumes without
redoing a finished one, and a run whose env raises ends by name while the others finish."""

from __future__ import annotations

import hashlib
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent

#: Two checkpoints and two evaluations a run, on the short ``low`` profile: seconds a run.
TINY = """\
ppo:
  total_timesteps: {steps}
  n_envs: 2
  n_steps: 64
  batch_size: 64
  n_epochs: 2
training:
  hops_per_episode: 40
  checkpoint_every_steps: 128
  eval_every_steps: 128
  eval_profile: low
"""


def _tiny(tmp_path: Path, steps: int = 256) -> Path:
    path = tmp_path / f"tiny-{steps}.yaml"
    path.write_text(TINY.format(steps=steps))
    return path


def _cli(*args: str, timeout: float = 300) -> subprocess.CompletedProcess[str]:
    """``slip-bench`` in a fresh interpreter on this checkout (its env workers import ``tests.raising_env``)."""
    env = dict(os.environ, PYTHONPATH=str(ROOT), MUJOCO_GL="egl")
    return subprocess.run([sys.executable, "-m", "slip_bench.cli", *args], capture_output=True, text=True,
                          env=env, cwd=ROOT, timeout=timeout)


def _evaluations(run_dir: Path) -> dict:
    history = json.loads((run_dir / "eval" / "history.json").read_text())
    return {key: history[key] for key in ("timesteps", "results", "speed_rmse")}


def _fingerprints(folder: Path) -> dict[str, tuple[int, str]]:
    return {str(p.relative_to(folder)): (p.stat().st_mtime_ns, hashlib.sha256(p.read_bytes()).hexdigest())
            for p in sorted(folder.rglob("*")) if p.is_file()}


@pytest.fixture(scope="module")
def local_runs(tmp_path_factory: pytest.TempPathFactory) -> Path:
    from slip_bench.cli import main

    tmp = tmp_path_factory.mktemp("local")
    out = tmp / "runs"
    assert main(["train", "--config", str(_tiny(tmp)), "--seeds", "2", "--workers", "2", "--out", str(out)]) == 0
    return out


@pytest.mark.slow
def test_two_seeds_evaluate_identically_on_the_local_and_the_ray_backend(local_runs: Path, tmp_path: Path) -> None:
    import ray

    from slip_bench.cli import main

    out = tmp_path / "ray"
    assert main(["train", "--config", str(_tiny(tmp_path)), "--seeds", "2", "--backend", "ray", "--workers", "2",
                 "--out", str(out)]) == 0
    assert not ray.is_initialized(), "the Ray instance started for the runs must be shut down"
    for seed in (1000, 1001):
        local, remote = _evaluations(local_runs / f"seed-{seed}"), _evaluations(out / f"seed-{seed}")
        assert local["timesteps"] == [128, 256]
        assert remote == local, f"seed {seed}: the backends' evaluations differ"
    # Different seeds are different runs (else the equality above would hold by construction).
    assert _evaluations(local_runs / "seed-1000")["results"] != _evaluations(local_runs / "seed-1001")["results"]


@pytest.mark.slow
def test_a_killed_multi_seed_run_resumes_without_redoing_the_finished_seed(tmp_path: Path) -> None:
    from agents.multi_seed import last_checkpoint, read_status

    config, out = _tiny(tmp_path, steps=512), tmp_path / "runs"
    command = [sys.executable, "-m", "slip_bench.cli", "train", "--config", str(config), "--seeds", "2",
               "--workers", "1", "--out", str(out)]
    env = dict(os.environ, PYTHONPATH=str(ROOT), MUJOCO_GL="egl")
    process = subprocess.Popen(command, env=env, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                               start_new_session=True)
    first, second = out / "seed-1000", out / "seed-1001"
    deadline = time.monotonic() + 240
    try:
        while time.monotonic() < deadline and process.poll() is None:
            if last_checkpoint(second) is not None and (read_status(second) or {}).get("status") == "running":
                break
            time.sleep(0.1)
        assert process.poll() is None, "the command ended before seed 1001 had a checkpoint"
    finally:
        os.killpg(process.pid, signal.SIGKILL)  # the command and its env workers, as a power cut would
        process.wait()
    assert (read_status(first) or {}).get("status") == "finished"
    assert (read_status(second) or {}).get("status") == "running"
    killed_at = last_checkpoint(second)
    steps_at_kill = int(killed_at.stem.rsplit("_", 2)[-2])
    assert steps_at_kill < 512
    finished_files = _fingerprints(first)

    result = _cli("train", "--config", str(config), "--seeds", "2", "--workers", "1", "--out", str(out))
    assert result.returncode == 0, result.stderr
    assert "seed 1000: finished (reused)" in result.stdout
    assert f"seed 1001: finished (resumed from {killed_at.name})" in result.stdout
    assert _fingerprints(first) == finished_files, "a finished seed was touched"
    status = read_status(second)
    assert status["status"] == "finished" and status["resumed_from"] == killed_at.name
    assert status["num_timesteps"] >= 512
    # The evaluations continue the checkpoint's history (not restarted from step 0).
    history = _evaluations(second)["timesteps"]
    assert history[: steps_at_kill // 128] == list(range(128, steps_at_kill + 1, 128)) and history[-1] >= 512


@pytest.mark.slow
def test_a_run_whose_env_raises_in_a_worker_ends_by_name_and_the_others_finish(tmp_path: Path) -> None:
    from agents.multi_seed import read_status

    out = tmp_path / "runs"
    result = _cli("train", "--config", str(_tiny(tmp_path)), "--seeds", "2", "--workers", "1", "--out", str(out),
                  "learner.env_id=tests.raising_env:RaisingHopper-v0", timeout=240)
    assert result.returncode == 1, result.stdout + result.stderr  # a run failed; the command did not hang
    failed = read_status(out / "seed-1001")
    assert failed["status"] == "failed"
    assert "RuntimeError: injected failure at step 5 of the env seeded 1002" in failed["error"]
    assert "seed 1001: failed: TrainingEnvError: training env 1 raised RuntimeError" in result.stdout
    assert read_status(out / "seed-1000")["status"] == "finished"
    assert (out / "seed-1000" / "final_model.zip").is_file()
    assert not (out / "seed-1001" / "final_model.zip").exists()


@pytest.mark.slow
def test_a_killed_ray_worker_has_its_run_resumed_and_nothing_finished_is_lost(tmp_path: Path) -> None:
    from agents.multi_seed import last_checkpoint, read_status

    config, out = _tiny(tmp_path, steps=512), tmp_path / "runs"
    command = [sys.executable, "-m", "slip_bench.cli", "train", "--config", str(config), "--seeds", "2",
               "--backend", "ray", "--workers", "2", "--out", str(out)]
    env = dict(os.environ, PYTHONPATH=str(ROOT), MUJOCO_GL="egl")
    process = subprocess.Popen(command, env=env, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                               start_new_session=True)
    first, second = out / "seed-1000", out / "seed-1001"
    killed_pid = None
    try:
        deadline = time.monotonic() + 300
        while time.monotonic() < deadline and process.poll() is None:
            status = read_status(second) or {}
            if (read_status(first) or {}).get("status") == "finished" and status.get("status") == "running" \
                    and last_checkpoint(second) is not None:
                killed_pid = status["pid"]
                os.kill(killed_pid, signal.SIGKILL)  # the Ray worker training seed 1001
                break
            time.sleep(0.1)
        assert killed_pid is not None, "seed 1001 never ran with a checkpoint while seed 1000 was finished"
        killed_at = last_checkpoint(second)
        finished_files = _fingerprints(first)
        stdout, stderr = process.communicate(timeout=300)
    finally:
        if process.poll() is None:
            os.killpg(process.pid, signal.SIGKILL)
            process.wait()
    assert process.returncode == 0, stdout + stderr
    status = read_status(second)
    assert status["status"] == "finished" and status["pid"] != killed_pid
    assert status["resumed_from"] is not None
    assert int(status["resumed_from"].rsplit("_", 2)[-2]) >= int(killed_at.stem.rsplit("_", 2)[-2])
    assert status["num_timesteps"] >= 512
    assert _fingerprints(first) == finished_files, "the finished seed was touched"
