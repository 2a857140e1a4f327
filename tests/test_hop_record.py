"""Each hop measurement and termination is declared once (slip_env.hop_record) and everything follows.

The record's fields and initial values, :class:`HopMeasurement`, ``info`` and the env docstring's lists
come from the declarations; a real hop writes every declared measurement (a field the loop never
writes would stay at its initial value: the gap this catches), and a missing piece fails loudly.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from slip_env import hop_kernel, hop_record, hop_state
from slip_env.hop_record import MEASUREMENTS, TERMINATION_NAMES, TERMINATIONS, HopMeasurement
from slip_env.hopper import SlipHopperEnv
from slip_env.info import ENV_INFO, INFO_NAMES, check_info, documented
from slip_env.info import TERMINATIONS as ENV_TERMINATIONS

ACTION = np.array([2e4, 0.3], dtype=np.float32)


def test_the_record_holds_every_measurement_at_its_initial_value_before_the_hop() -> None:
    hop = np.zeros(1, hop_state.HOP_STATE)
    hop[0]["stance_time_s"] = 1.0  # a previous hop's value must not survive
    hop_state.start_hop(hop, hop_state.HopCommand(2e4, 0.3, 0.0), time_s=5.0, timestep_s=1e-4)
    for m in MEASUREMENTS:
        assert hop_state.HOP_STATE[m.field] == np.dtype(m.dtype), m.field
        value = hop[0][m.field]
        assert (math.isnan(value) and math.isnan(m.initial)) or value == m.initial, m.field
    assert (hop[0]["stiffness_n_per_m"], hop[0]["time_s"], hop[0]["next_frame_s"]) == (2e4, 5.0, math.inf)


def test_hop_measurement_and_info_follow_the_declarations() -> None:
    assert [f.name for f in dataclasses.fields(HopMeasurement)] == [m.name for m in MEASUREMENTS]
    blank = HopMeasurement()
    assert blank.termination is None and blank.contact_dropouts == 0 and math.isnan(blank.stance_time)
    assert (blank.push_impulse_n_s, blank.push_time_s) == (0.0, math.inf)
    assert (*[m.name for m in MEASUREMENTS], *[e.name for e in ENV_INFO]) == INFO_NAMES
    assert len(set(INFO_NAMES)) == len(INFO_NAMES)


def test_one_home_for_the_termination_names_and_codes() -> None:
    assert ENV_TERMINATIONS == tuple(t.name for t in TERMINATIONS) == TERMINATION_NAMES[1:]
    codes = {"unstable": hop_kernel.UNSTABLE, "fall_height": hop_kernel.FALL_HEIGHT,
             "fall_pitch": hop_kernel.FALL_PITCH, "no_apex": hop_kernel.NO_APEX, "foot_slip": hop_kernel.FOOT_SLIP}
    assert {name: TERMINATION_NAMES[code] for name, code in codes.items()} == {name: name for name in codes}
    assert TERMINATION_NAMES[hop_kernel.NO_TERMINATION] is None


def test_a_hop_writes_every_declared_measurement() -> None:
    env = SlipHopperEnv(push_probability=1.0, push_impulse_n_s=5.0)
    env.reset(seed=3, options={"target_speed": 2.0})
    start_s = float(env.data.time)
    *_, terminated, _, info = env.step(ACTION)
    assert not terminated
    assert set(info) == set(INFO_NAMES) and len(info) == len(INFO_NAMES)
    for m in MEASUREMENTS:
        if m.name == "termination":
            assert info[m.name] is None
        elif m.name == "contact_dropouts":
            assert info[m.name] == 0
        else:  # every float measurement was reached: finite, not its initial NaN / inf / 0.0
            assert math.isfinite(info[m.name]) and info[m.name] != m.initial, m.name
    # The push the config asks (every hop, 5 N s of either sign) is applied inside this hop.
    assert start_s <= info["push_time_s"] < info["time"] and abs(info["push_impulse_n_s"]) == 5.0
    env.close()


def test_the_docstring_lists_every_info_key_and_termination_once() -> None:
    doc = SlipHopperEnv.__doc__
    for name in INFO_NAMES:
        assert doc.count(f"- ``{name}`` (") == 1, name
    for name in ENV_TERMINATIONS:
        assert doc.count(f'- ``"{name}"``: ') == 1, name
    assert "<" + "hop-measurements>" not in doc


def test_a_gap_fails_loudly() -> None:
    with pytest.raises(RuntimeError, match="exactly once"):
        documented("no markers here")
    info = {name: 0.0 for name in INFO_NAMES}
    check_info(info)
    del info["foot_slip"]
    info["foot_slide"] = 0.0
    with pytest.raises(RuntimeError, match=r"missing \['foot_slip'\], undeclared \['foot_slide'\]"):
        check_info(info)
    short = np.dtype([(f, d) for f, d in hop_record.MEASUREMENT_FIELDS if f != "foot_slip_m"])
    with pytest.raises(ValueError, match="foot_slip_m"):
        hop_record.initial_values(short)
