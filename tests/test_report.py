"""The evaluation report is written whole or not at all, and its files hold what they say."""

import json
from pathlib import Path

import numpy as np
import pytest

from evaluation.runs.report import write_report
from evaluation.runs.run_cache import read_run_csv, write_run_csv
from evaluation.runs.run_spec import RunLog, RunSpec
from evaluation.shared.episode import LOG_COLUMNS
from evaluation.shared.metrics import METRIC_NAMES


def fake_log(policy: str, seed: int, speed_offset: float, termination: str | None = None) -> RunLog:
    hops = 12
    columns = {name: np.zeros(hops) for name in LOG_COLUMNS}
    columns["hop"] = np.arange(hops, dtype=float)
    columns["target_speed"] = np.repeat([1.0, 2.0], hops // 2)
    columns["forward_speed"] = columns["target_speed"] + speed_offset
    columns["sweep_angle"] = np.full(hops, 0.4)
    columns["theta_max"] = np.full(hops, 0.4)
    columns["stance_time"] = np.full(hops, 0.2)
    columns["desired_stance_time"] = np.full(hops, 0.2)
    columns["stiffness"] = np.full(hops, 8000.0)
    return RunLog(RunSpec(policy, "paper", seed), columns, termination)


LOGS = [fake_log("tmm", 0, 0.1), fake_log("tmm", 1, 0.3), fake_log("hmm", 0, 0.5, "fall_height")]
LOGS[1].columns["action_clipped"][[2, 5, 7]] = 1.0  # the env clipped three of this run's actions


def test_report_contents(tmp_path: Path) -> None:
    out = tmp_path / "report"
    write_report(LOGS, out, title="test")
    metrics = json.loads((out / "metrics.json").read_text())
    assert list(metrics) == ["tmm", "hmm"]
    assert set(metrics["tmm"]) == set(METRIC_NAMES)
    assert metrics["tmm"]["speed_rmse"]["mean"] == pytest.approx(0.2)
    assert metrics["tmm"]["speed_rmse"]["std"] == pytest.approx(0.1)
    assert metrics["hmm"]["falls"]["mean"] == 1.0
    assert metrics["tmm"]["sweep_utilisation"]["mean"] == pytest.approx(0.5)
    assert metrics["tmm"]["action_clipped_hops"] == {"mean": 1.5, "std": 1.5, "total": 3.0}
    assert metrics["hmm"]["action_clipped_hops"]["total"] == 0.0
    report = (out / "report.md").read_text()
    assert "| tmm |" in report and "| hmm |" in report
    assert "clipped actions (hops)" in report and "1.5 ± 1.5" in report
    for name in ("speed_tracking.png", "sweep_angle.png", "stance_time.png", "stiffness.png"):
        assert (out / name).stat().st_size > 1000
    assert sorted(p.name for p in (out / "logs").iterdir()) == sorted(f"{log.spec.key}.csv" for log in LOGS)


def test_report_is_whole_or_absent(tmp_path: Path) -> None:
    out = tmp_path / "report"
    write_report(LOGS[:1], out, title="first")
    before = {p.name: p.read_bytes() for p in out.iterdir() if p.is_file()}

    def broken_plot(logs: list, folder: Path) -> list:
        (folder / "half.png").write_bytes(b"partial")
        raise RuntimeError("plotting failed")

    with pytest.raises(RuntimeError, match="plotting failed"):
        write_report(LOGS, out, title="second", plot=broken_plot, force=True)
    after = {p.name: p.read_bytes() for p in out.iterdir() if p.is_file()}
    assert after == before
    assert not any(p.name.startswith(".") for p in tmp_path.iterdir())


def test_run_csv_round_trip_and_incomplete_file(tmp_path: Path) -> None:
    log = LOGS[2]
    path = tmp_path / "run.csv"
    write_run_csv(log, path)
    back = read_run_csv(log.spec, path)
    assert back.termination == "fall_height"
    for name in LOG_COLUMNS:
        np.testing.assert_array_equal(back.columns[name], log.columns[name])
    path.write_text("\n".join(path.read_text().splitlines()[:-1]))
    with pytest.raises(ValueError, match="incomplete"):
        read_run_csv(log.spec, path)
