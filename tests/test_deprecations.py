"""Public names that moved or were renamed keep working until 0.7.0, each with a DeprecationWarning that names
the new place (CHANGELOG.md, Deprecated)."""

from __future__ import annotations

import importlib

import numpy as np
import pytest

from baselines.policies import ClosedFormPolicy
from slip_common.deprecation import moved_names
from slip_model import observation as obs_index

#: (old module, old name, new module, new name) of every moved name.
MOVED = [
    ("slip_env.controller", "LiftoffDetector", "slip_env.physics_check", "LiftoffDetector"),
    ("slip_env.controller", "LIFTOFF_STATE", "slip_env.liftoff", "LIFTOFF_STATE"),
    ("slip_env.controller", "LIFTOFF_COMPRESSION_FRACTION", "slip_env.liftoff", "LIFTOFF_COMPRESSION_FRACTION"),
    ("slip_env.controller", "LIFTOFF_DEBOUNCE_S", "slip_env.liftoff", "LIFTOFF_DEBOUNCE_S"),
    ("slip_env.controller", "liftoff_debounce_steps", "slip_env.liftoff", "liftoff_debounce_steps"),
    ("slip_env.controller", "liftoff_reset", "slip_env.liftoff", "liftoff_reset"),
    ("slip_env.controller", "liftoff_update", "slip_env.liftoff", "liftoff_update"),
    ("slip_env.hop_kernel", "HOP_STATE", "slip_env.hop_state", "HOP_STATE"),
    ("slip_env.hop_kernel", "LOOP_PARAMS", "slip_env.hop_state", "LOOP_PARAMS"),
    ("slip_env.hop_kernel", "start_hop", "slip_env.hop_state", "start_hop_positional"),
    ("slip_env.hopper", "ENV_INFO", "slip_env.info", "ENV_INFO"),
    ("slip_env.hopper", "INFO_NAMES", "slip_env.info", "INFO_NAMES"),
    ("slip_env.hopper", "InfoEntry", "slip_env.info", "InfoEntry"),
    ("slip_env.hopper", "TERMINATIONS", "slip_env.info", "TERMINATIONS"),
    ("slip_env.hopper", "RESET_OPTIONS", "slip_env.episode", "RESET_OPTIONS"),
    ("slip_env.hopper", "IN_HOP_RENDER_MODES", "slip_env.display", "IN_HOP_RENDER_MODES"),
    ("slip_env.hopper", "CAMERA_HEIGHT_M", "slip_env.rendering", "CAMERA_HEIGHT_M"),
    ("slip_env.hopper", "CONTACT_FORCE_M_PER_BODY_WEIGHT", "slip_env.rendering", "CONTACT_FORCE_M_PER_BODY_WEIGHT"),
]


@pytest.mark.parametrize(("old_module", "old_name", "new_module", "new_name"), MOVED,
                         ids=[f"{m}.{n}" for m, n, _, _ in MOVED])
def test_a_moved_name_warns_and_is_the_new_one(old_module: str, old_name: str, new_module: str, new_name: str) -> None:
    old = importlib.import_module(old_module)
    with pytest.warns(DeprecationWarning, match=rf"{old_module}\.{old_name} is deprecated: use {new_module}\.{new_name}"
                      r" \(the old name goes in 0\.7\.0\)"):
        value = getattr(old, old_name)
    assert value is getattr(importlib.import_module(new_module), new_name)


def test_retired_names_keep_their_last_value_and_unknown_names_fail() -> None:
    from slip_env import hopper

    with pytest.warns(DeprecationWarning, match="renderer's own frame clock"):
        assert hopper.FRAME_CLOCK_TICK_S == 1e-3
    with pytest.warns(DeprecationWarning, match="copies the episode state whole"):
        assert "_hop" in hopper.SNAPSHOT_ATTRIBUTES
    with pytest.raises(AttributeError, match="has no attribute 'NOPE'"):
        _ = hopper.NOPE
    getter = moved_names("some.module", {"A": "math:pi"})
    with pytest.warns(DeprecationWarning, match=r"some\.module\.A is deprecated: use math\.pi"):
        assert getter("A") == pytest.approx(3.14159265)


def test_the_old_start_hop_takes_its_old_arguments() -> None:
    from slip_env import hop_kernel
    from slip_env.hop_state import HOP_STATE, HopCommand, start_hop

    old, new = np.zeros(1, HOP_STATE), np.zeros(1, HOP_STATE)
    with pytest.warns(DeprecationWarning, match="start_hop"):
        hop_kernel.start_hop(old, 2e4, 0.3, 0.01, 5.0, 1e-4, None, 0.02, 5.25, 3.0)
    start_hop(new, HopCommand(2e4, 0.3, 0.01, 0.25, 3.0), time_s=5.0, timestep_s=1e-4, ground_height_m=0.02)
    assert old.tobytes() == new.tobytes()


def test_touchdown_angle_is_plan_touchdown_angle_with_its_old_error_sign() -> None:
    observation = np.zeros(obs_index.OBSERVATION_SIZE)
    observation[obs_index.FORWARD_SPEED], observation[obs_index.TARGET_SPEED] = 3.2, 3.0
    observation[obs_index.LAST_STANCE_TIME], observation[obs_index.APEX_HEIGHT] = 0.12, 0.7
    old, new = ClosedFormPolicy("tmm"), ClosedFormPolicy("tmm")
    for _ in range(3):  # the PID state advances alike
        with pytest.warns(DeprecationWarning, match="plan_touchdown_angle"):
            angle_old, error_old = old.touchdown_angle(observation)
        angle_new, error_new = new.plan_touchdown_angle(observation)
        assert angle_old == angle_new and error_old == -error_new
    # The speed error is target - forward, as the residual's, and asking for it changes nothing.
    assert new.speed_error(observation) == pytest.approx(-0.2)
    asked = ClosedFormPolicy("tmm")
    for _ in range(5):
        asked.speed_error(observation)
    assert asked.plan_touchdown_angle(observation) == ClosedFormPolicy("tmm").plan_touchdown_angle(observation)
