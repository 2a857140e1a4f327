"""The tabulated exact stiffness: accuracy and feasibility on seeded random points, against the solvers."""

import math
import shutil
from pathlib import Path

import numpy as np
import pytest

from slip_bench.cli import SUBCOMMANDS
from slip_model.stance import numerical_stiffness
from slip_model.stance_batch import numerical_stiffness_batch
from slip_model.table import DEFAULT_TABLE_PATH, DOMAIN, build_table, load_table, table_stiffness

GRAVITIES = (9.81, 3.71, 1.62)


def _domain_sample(count: int, seed: int) -> tuple[np.ndarray, ...]:
    rng = np.random.default_rng(seed)

    def uniform(key: str) -> np.ndarray:
        return rng.uniform(*DOMAIN[key], count)

    return (
        uniform("mass_kg"),
        uniform("leg_length_m"),
        np.radians(uniform("touchdown_angle_deg")),
        uniform("forward_speed_m_per_s"),
        uniform("vertical_speed_m_per_s"),
        rng.choice(GRAVITIES, count),
    )


@pytest.mark.parametrize("criterion", ["time", "symmetric"])
def test_table_within_one_percent_and_mask_agrees(criterion: str) -> None:
    mass, leg, angle, speed, vy, gravity = _domain_sample(3000, seed=2024 + len(criterion))
    exact = numerical_stiffness_batch(mass, leg, angle, speed, vy, gravity=gravity, criterion=criterion).stiffness
    table, reason = table_stiffness(mass, leg, angle, speed, vy, gravity=gravity, criterion=criterion,
                                    return_reason=True)
    assert np.mean(np.isfinite(exact) == np.isfinite(table)) >= 0.99
    both = np.isfinite(exact) & np.isfinite(table)
    assert np.max(np.abs(table[both] / exact[both] - 1)) <= 0.01
    assert set(np.unique(reason[np.isnan(table)])) <= {"no_solution", "unresolved"}  # never outside_table
    assert np.all(reason[np.isfinite(table)] == "ok")


@pytest.mark.parametrize("criterion", ["time", "symmetric"])
def test_table_against_the_scipy_reference(criterion: str) -> None:
    for mass, leg, angle, speed, vy, gravity in zip(*_domain_sample(3, seed=5), strict=True):
        speed = max(speed, 4.0)  # feasible for every angle and gravity
        reference = numerical_stiffness(mass, leg, angle, speed, vy, gravity=gravity, criterion=criterion,
                                        method="scipy", rtol=1e-10).stiffness
        value = table_stiffness(mass, leg, angle, speed, vy, gravity=gravity, criterion=criterion)
        assert isinstance(value, float)
        assert value == pytest.approx(reference, rel=0.01)


def test_spec_sanity_values() -> None:
    speeds = np.array([3.0, 10.0, 15.0])
    k_time = table_stiffness(30.0, 1.0, math.radians(30.0), speeds, -1.0)
    k_sym = table_stiffness(30.0, 1.0, math.radians(30.0), speeds, -1.0, criterion="symmetric")
    np.testing.assert_allclose(k_time, [3176.0, 9092.0, 12986.0], rtol=5e-3)
    np.testing.assert_allclose(k_sym, [2469.0, 8265.0, 11944.0], rtol=5e-3)


def test_no_solution_and_outside_are_nan_with_a_reason() -> None:
    # 1 m/s cannot vault a 1 m leg touching down at 30 deg.
    value, reason = table_stiffness(30.0, 1.0, math.radians(30.0), 1.0, -1.0, return_reason=True)
    assert math.isnan(value) and reason == "no_solution"
    with pytest.raises(Exception, match="no stiffness"):
        numerical_stiffness(30.0, 1.0, math.radians(30.0), 1.0, -1.0)
    values, reasons = table_stiffness(30.0, 1.0, np.radians([60.0, 30.0]), 10.0, np.array([-1.0, 0.0]),
                                      return_reason=True)
    assert np.all(np.isnan(values)) and list(reasons) == ["outside_table", "outside_table"]


def test_shape_and_named_errors() -> None:
    result = table_stiffness(30.0, 0.6, np.radians([[20.0], [30.0]]), np.array([5.0, 8.0, 12.0]), -1.0)
    assert result.shape == (2, 3) and np.all(np.isfinite(result))
    for kwargs, name in [({"criterion": "fast"}, "criterion"), ({"gravity": 0.0}, "gravity"),
                         ({"gravity": True}, "gravity")]:
        with pytest.raises(ValueError, match=name):
            table_stiffness(30.0, 0.6, 0.5, 5.0, -1.0, **kwargs)
    with pytest.raises(ValueError, match="leg_length"):
        table_stiffness(30.0, "0.6", 0.5, 5.0, -1.0)


def test_mass_and_scale_invariance() -> None:
    base = table_stiffness(30.0, 0.6, 0.5, 5.0, -1.0)
    assert table_stiffness(60.0, 0.6, 0.5, 5.0, -1.0) == pytest.approx(2 * base, rel=1e-12)


def test_tampered_table_is_rejected(tmp_path: Path) -> None:
    copy = tmp_path / "table.npz"
    shutil.copy(DEFAULT_TABLE_PATH, copy)
    with np.load(copy) as data:
        arrays = {name: data[name] for name in data.files}
    arrays["q_time"] = arrays["q_time"] * (1 + 1e-6)
    np.savez(copy, **arrays)
    with pytest.raises(ValueError, match="hash"):
        load_table(copy)


def test_build_table_round_trip(tmp_path: Path) -> None:
    path = build_table(tmp_path / "small.npz", shape=(5, 6, 5))
    table = load_table(path)
    assert table.grid.shape == (5, 6, 5) and table.q["time"].shape == (5, 6, 5)
    assert np.array_equal(np.isfinite(table.q["symmetric"]), table.feasible["symmetric"])
    shipped = load_table(DEFAULT_TABLE_PATH)
    assert shipped.grid.theta_range == pytest.approx(table.grid.theta_range)
    assert SUBCOMMANDS["build-table"][0] == "evaluation.build_table"


def test_build_table_command_writes_atomically(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """A build that fails leaves the previous table file untouched (no half-written npz)."""
    import evaluation.build_table as command
    from slip_bench.cli import main

    target = tmp_path / "table.npz"
    target.write_bytes(b"previous")

    def failing_build(path: Path) -> Path:
        Path(path).write_bytes(b"half")
        raise OSError("disk full")

    monkeypatch.setattr(command, "build_table", failing_build)
    assert main(["build-table", "--out", str(target)]) == 1
    assert target.read_bytes() == b"previous"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["table.npz"]
