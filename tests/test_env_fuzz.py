"""Property tests of the env's input layer: every input is accepted with a finite result or refused by name.

Seeded (``derandomize=True``) and small, so the suite stays quick and replays; the long version is
``benchmarks/fuzz_env.py N``.
"""

import math

import gymnasium as gym
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import slip_env  # noqa: F401
from slip_env.config import CONTROLLER_BOUNDS, ENV_BOUNDS, HOPPER_BOUNDS
from slip_env.hopper import SlipHopperEnv
from slip_env.validation import MAX_SPEED_M_PER_S, InvalidInputError

FUZZ = settings(derandomize=True, max_examples=25, deadline=None,
                suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
ENV = SlipHopperEnv()
BOUNDS = {**HOPPER_BOUNDS, **CONTROLLER_BOUNDS, **ENV_BOUNDS}

junk = st.one_of(
    st.none(), st.booleans(), st.text(max_size=4), st.complex_numbers(allow_nan=False),
    st.just({"k": 1}), st.just(object()), st.lists(st.floats(), max_size=3),
    st.floats(allow_nan=True, allow_infinity=True), st.integers(-10**20, 10**20), st.just(np.bool_(True)),
)
actions = st.one_of(
    st.tuples(st.floats(-1e7, 1e7), st.floats(-5, 5)).map(lambda t: np.array(t, dtype=np.float32)),
    st.lists(st.floats(allow_nan=True, allow_infinity=True), min_size=0, max_size=3),
    st.lists(junk, min_size=2, max_size=2),
    st.just(np.array([1e4 + 1j, 0.3])), st.just(np.array([True, False])), st.just(np.array([1e4, 0.3], dtype=object)),
    st.just(["1e4", "0.3"]), st.just({"k": 1}), junk,
)


def _finite(observation: np.ndarray) -> bool:
    return bool(np.all(np.isfinite(observation)))


@FUZZ
@given(action=actions)
def test_step_accepts_or_names_every_action(action) -> None:
    ENV.reset(seed=0, options={"target_speed": 2.0})
    try:
        observation, reward, *_ = ENV.step(action)
    except InvalidInputError as exc:
        assert str(exc).startswith("action"), exc
        return
    assert _finite(observation) and math.isfinite(reward)


speeds = st.one_of(st.floats(0, MAX_SPEED_M_PER_S), st.floats(0, 30).map(np.float32), st.integers(0, 30), junk)


class ListProfile:
    """A user's profile returning the given values (any type), one per hop."""

    def __init__(self, values, num_hops) -> None:
        self.values, self.num_hops = values, num_hops

    def target_speed(self, hop: int):
        return self.values[hop % len(self.values)]


options = st.fixed_dictionaries({}, optional={
    "target_speed": speeds,
    "initial_speed": speeds,
    "speed_profile": st.builds(ListProfile, st.lists(speeds, min_size=1, max_size=3),
                               st.one_of(st.integers(1, 5), junk)),
    "target_sped": st.just(1.0),
})


@FUZZ
@given(options=st.one_of(options, junk), seed=st.one_of(st.none(), st.integers(0, 2**31), junk))
def test_reset_and_a_hop_accept_or_name_every_option(options, seed) -> None:
    try:
        observation, info = ENV.reset(seed=seed, options=options)
        assert _finite(observation)
        assert 0 <= info["initial_speed"] <= MAX_SPEED_M_PER_S
        observation, reward, *_ = ENV.step(np.array([7402.0, 0.34], dtype=np.float32))
    except InvalidInputError as exc:
        assert str(exc).split()[0] in ("seed", "options", "reset", "speed_profile.num_hops") or str(exc).startswith(
            "speed_profile"), exc
        return
    assert _finite(observation) and math.isfinite(reward)


def _kwarg_values(name: str):
    low, high, _ = BOUNDS[name]
    inside = st.floats(low, high) if isinstance(low, float) else st.integers(int(low), int(high))
    return st.one_of(inside, st.floats(allow_nan=True, allow_infinity=True), junk)


kwargs = st.sampled_from(sorted(BOUNDS)).flatmap(lambda name: st.tuples(st.just(name), _kwarg_values(name)))


@FUZZ
@given(items=st.lists(kwargs, min_size=1, max_size=3, unique_by=lambda kv: kv[0]))
def test_make_accepts_or_names_every_kwarg(items) -> None:
    overrides = dict(items)
    try:
        env = gym.make("SlipHopper-v0", **overrides)
    except ValueError as exc:
        assert any(name in str(exc) for name in (*overrides, "shank")), exc
        return
    observation, _ = env.reset(seed=0, options={"target_speed": 1.0})
    assert _finite(observation)
    observation, reward, *_ = env.step(np.array([7402.0, 0.3], dtype=np.float32))
    assert _finite(observation) and math.isfinite(reward)
    env.close()


# The exact cases of the issue, each once.
@pytest.mark.parametrize("action", [
    {"k": 1}, np.array([1e4, 0.3], dtype=object), np.array([1e4 + 1j, 0.3]), [1e4 + 0j, 0.3], ["1e4", "0.3"],
    np.array([True, False]), [True, 0.3],
])
def test_malformed_actions_are_named(action) -> None:
    ENV.reset(seed=0)
    with pytest.raises(InvalidInputError, match=r"^action"):
        ENV.step(action)


@pytest.mark.parametrize(("options", "key"), [
    ({"target_speed": 1e300}, "target_speed"),
    ({"initial_speed": 1e300}, "initial_speed"),
    ({"initial_speed": None}, "initial_speed"),
    ({"target_speed": 31.0}, "target_speed"),
    ({"speed_profile": ListProfile([float("nan")], 5)}, r"target_speed\(0\)"),
    ({"speed_profile": ListProfile(["fast"], 5)}, r"target_speed\(0\)"),
    ({"speed_profile": ListProfile([2.0], "10")}, "num_hops"),
])
def test_bad_reset_options_are_named(options, key: str) -> None:
    with pytest.raises(InvalidInputError, match=key):
        ENV.reset(seed=0, options=options)


def test_a_profile_turning_bad_mid_episode_is_named_before_the_hop() -> None:
    ENV.reset(seed=0, options={"speed_profile": ListProfile([2.0, float("inf")], 10), "initial_speed": 2.0})
    with pytest.raises(InvalidInputError, match=r"target_speed\(1\)"):
        ENV.step(np.array([7402.0, 0.34], dtype=np.float32))


def test_numpy_reals_are_accepted_alike() -> None:
    for value in (2, 2.0, np.float32(2.0), np.float64(2.0), np.int64(2)):
        observation, info = ENV.reset(seed=0, options={"target_speed": value, "initial_speed": value})
        assert info["initial_speed"] == 2.0 and observation[2] == 2.0
    assert SlipHopperEnv(mass_kg=np.float32(31.0), max_hops=np.int64(5)).config.env.max_hops == 5


@pytest.mark.parametrize(("key", "value"), [
    ("timestep_s", 1e-9), ("mass_kg", 1e-9), ("apex_time_cap_s", 1e9), ("render_width", 100_000),
    ("leg_rest_length_m", 100.0), ("friction_coefficient", 0.0),
])
def test_env_kwargs_have_physical_bounds(key: str, value: float) -> None:
    with pytest.raises(ValueError, match=rf"{key} must be in \["):
        gym.make("SlipHopper-v0", **{key: value})


def test_a_diverging_hop_ends_unstable_at_once() -> None:
    """The keywords and reset of the 50k-hop fuzz's hang (seed 20): the hop diverges at once.

    MuJoCo's automatic reset on a divergence rewound ``data.time`` every step, so the hop loop's
    clock-driven checks never came and one ``step`` ran for ever; it must end the hop as
    ``"unstable"`` within a few control periods, with a finite observation.
    """
    import signal

    env = gym.make("SlipHopper-v0", contact_dampratio=0.01499685672368943,
                   leg_servo_damping_ratio=16.339357138327127, normalize_actions=True)
    env.reset(seed=1298923752, options={"target_speed": 11.067545909443483, "initial_speed": 0.5801062918657118})
    sim = env.unwrapped.sim

    def _hung(_signum, _frame):
        raise TimeoutError("the diverging hop did not end within 20 s")

    previous = signal.signal(signal.SIGALRM, _hung)
    signal.alarm(20)  # before the fix this step never returned; the alarm makes that a failure
    try:
        observation, reward, terminated, _, info = env.step(np.array([-0.5744794, 0.73424035], dtype=np.float32))
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)
    assert terminated and info["termination"] == "unstable"
    assert _finite(observation) and math.isfinite(reward)
    assert sim.data.time < 0.1 and sim.physics_steps < 2000  # it ended where it diverged (0.018 s)
    # A reset after the divergence starts from a finite state with the warnings cleared.
    observation, _ = env.reset(seed=1, options={"target_speed": 2.0})
    assert _finite(observation) and sim.state_is_finite() and not sim.has_unstable_warning()


def test_a_divergence_never_rewinds_the_clock() -> None:
    """A state MuJoCo flags as diverging ends the hop as ``"unstable"`` where it happened.

    With MuJoCo's automatic reset the data went back to the model's rest pose at time 0, and the hop
    ran on from there until the clock caught up with the next control period.
    """
    env = SlipHopperEnv()
    env.reset(seed=0, options={"target_speed": 3.0})
    for _ in range(3):
        env.step(np.array([8000.0, 0.3], dtype=np.float32))
    sim = env.sim
    time_before = float(sim.data.time)
    sim.data.qvel[:] = 1e12  # over MuJoCo's mjMAXVAL: the first step flags the state as bad
    observation, reward, terminated, _, info = env.step(np.array([8000.0, 0.3], dtype=np.float32))
    assert terminated and info["termination"] == "unstable"
    assert _finite(observation) and math.isfinite(reward)
    assert time_before < sim.data.time <= time_before + 0.01  # no rewind, and it ended within a period or two


@pytest.mark.parametrize("speed", [1e12, 1e37])
def test_a_diverged_state_is_never_observed(speed: float) -> None:
    """A huge but finite diverged state (over float32's range at 1e37) is not turned into an observation."""
    env = SlipHopperEnv()
    first, _ = env.reset(seed=0, options={"target_speed": 3.0})
    env.sim.data.qvel[:] = speed
    observation, _, terminated, _, info = env.step(np.array([8000.0, 0.3], dtype=np.float32))
    assert terminated and info["termination"] == "unstable"
    np.testing.assert_array_equal(observation, first)  # the last apex's observation
    assert math.isnan(info["x_position"]) and math.isnan(info["body_pitch"])
