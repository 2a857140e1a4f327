"""The compiled exact stance and search against the scipy reference, the batch form, and the named errors."""

import math
import warnings

import numpy as np
import pytest

from slip_model.stance import NoStanceSolutionError, StanceOutcome, numerical_stiffness
from slip_model.stance_batch import numerical_stiffness_batch
from slip_model.stiffness import hmm_stiffness, tmm_implicit_stiffness, tmm_stiffness

MASS, LEG, ANGLE, VY = 30.0, 1.0, math.radians(30.0), -1.0


def _seeded_touchdowns(count: int, seed: int) -> list[tuple[float, ...]]:
    """Random feasible-looking touchdowns over the declared domain (mass, L0, theta0, u, vy0, g)."""
    rng = np.random.default_rng(seed)
    return [
        (
            float(rng.uniform(1, 100)),
            float(rng.uniform(0.3, 1.5)),
            math.radians(float(rng.uniform(10, 35))),
            float(rng.uniform(4, 15)),
            float(rng.uniform(-3, -0.25)),
            float(rng.choice([9.81, 3.71, 1.62])),
        )
        for _ in range(count)
    ]


@pytest.mark.parametrize("criterion", ["time", "symmetric"])
def test_compiled_agrees_with_scipy(criterion: str) -> None:
    for mass, leg, angle, speed, vy, gravity in _seeded_touchdowns(4, seed=12):
        kwargs = dict(gravity=gravity, criterion=criterion, rtol=1e-10)
        scipy = numerical_stiffness(mass, leg, angle, speed, vy, method="scipy", **kwargs)
        compiled = numerical_stiffness(mass, leg, angle, speed, vy, **kwargs)
        assert compiled.stiffness == pytest.approx(scipy.stiffness, rel=1e-8)
        assert compiled.stance.stance_time == pytest.approx(scipy.stance.stance_time, rel=1e-8)
        assert compiled.stance.liftoff_angle == pytest.approx(scipy.stance.liftoff_angle, rel=1e-8)
        assert compiled.stance.max_compression == pytest.approx(scipy.stance.max_compression, rel=1e-6)
        assert compiled.stance.min_height == pytest.approx(scipy.stance.min_height, rel=1e-8)
        assert compiled.stance.outcome is StanceOutcome.LIFTOFF and compiled.stance.solution is None


def test_compiled_result_type_and_fields() -> None:
    solution = numerical_stiffness(MASS, LEG, ANGLE, 10.0, VY, rtol=1e-9)
    assert solution.criterion == "time" and solution.stance.stiffness == solution.stiffness
    assert solution.stance.stance_time == pytest.approx(2 * LEG * math.sin(ANGLE) / 10.0, rel=1e-9)
    assert abs(solution.relative_residual) <= 1e-9 and solution.iterations >= 1
    assert solution.stance_evaluations == solution.iterations + 1


def test_batch_equals_scalar_and_reports_failures() -> None:
    points = _seeded_touchdowns(6, seed=3)
    mass, leg, angle, speed, vy, gravity = (np.array(column) for column in zip(*points, strict=True))
    batch = numerical_stiffness_batch(mass, leg, angle, speed, vy, gravity=gravity, criterion="symmetric")
    assert batch.stiffness.shape == (6,) and np.all(batch.converged)
    for index, point in enumerate(points):
        single = numerical_stiffness(*point[:5], gravity=point[5], criterion="symmetric", rtol=1e-10)
        assert batch.stiffness[index] == pytest.approx(single.stiffness, rel=1e-12)
    # 1 m/s cannot vault a 1 m leg at 30 deg: NaN with a status, not an exception or a number.
    failed = numerical_stiffness_batch(MASS, LEG, ANGLE, np.array([1.0, 10.0]), VY)
    assert np.isnan(failed.stiffness[0]) and failed.status[0] != 0
    assert failed.stiffness[1] == pytest.approx(9092.0, rel=5e-4)


@pytest.mark.parametrize("method", ["compiled", "scipy"])
def test_no_solution_is_named_for_both_methods(method: str) -> None:
    with pytest.raises(NoStanceSolutionError, match="no stiffness"):
        numerical_stiffness(MASS, LEG, ANGLE, 1.0, VY, method=method)


@pytest.mark.parametrize("function", [tmm_stiffness, hmm_stiffness, tmm_implicit_stiffness, numerical_stiffness])
@pytest.mark.parametrize(("position", "value", "name"), [(0, True, "mass"), (1, "0.6", "leg_length"),
                                                         (3, np.array(["1"]), "forward_speed")])
def test_bool_and_str_are_rejected(function, position: int, value, name: str) -> None:
    args = [MASS, LEG, ANGLE, 10.0, VY]
    args[position] = value
    with pytest.raises(ValueError, match=name):
        function(*args)


@pytest.mark.parametrize("function", [tmm_stiffness, hmm_stiffness, tmm_implicit_stiffness])
def test_extreme_floats_give_named_errors_or_normal_values(function) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no RuntimeWarning may leak
        for position, value, name in [(3, 1e-160, "forward_speed"), (3, 1e200, "forward_speed"),
                                      (0, 1e-320, "mass"), (1, 1e-200, "leg_length|no .*root")]:
            args = [MASS, LEG, ANGLE, 10.0, VY]
            args[position] = value
            with pytest.raises(ValueError, match=name):
                function(*args)
            with pytest.raises(ValueError, match=name):
                function(*[np.array([a]) for a in args])
        value = function(MASS, LEG, ANGLE, 10.0, -1e-160)
        assert np.finfo(float).tiny < value < math.inf


def test_numerical_stiffness_names_what_the_caller_passed() -> None:
    with pytest.raises(ValueError, match="forward_speed") as caught:
        numerical_stiffness(MASS, LEG, ANGLE, 1e-160, VY)
    assert not str(caught.value).startswith("stiffness")
    with pytest.raises(ValueError, match="max_iterations"):
        numerical_stiffness(MASS, LEG, ANGLE, 10.0, VY, max_iterations=10**9)
    with pytest.raises(ValueError, match="method"):
        numerical_stiffness(MASS, LEG, ANGLE, 10.0, VY, method="fast")
    with pytest.raises(ValueError, match="rtol"):
        numerical_stiffness(MASS, LEG, ANGLE, 10.0, VY, rtol=True)


def test_scalar_fast_paths_equal_the_array_paths() -> None:
    for function in (tmm_stiffness, hmm_stiffness, tmm_implicit_stiffness):
        for point in _seeded_touchdowns(5, seed=7):
            scalar = function(*point[:5], gravity=point[5])
            array = function(*(np.array([v]) for v in point[:5]), gravity=point[5])
            assert isinstance(scalar, float)
            assert scalar == pytest.approx(float(array[0]), rel=1e-13)
