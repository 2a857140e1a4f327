"""The env's config: overrides apply (bare or section.key), the strategy has one place, unknown keys fail by name."""

import math
from pathlib import Path

import pytest

from slip_common.config import ConfigError
from slip_env.config import HopperConfig, load_hopper_config
from slip_env.hopper import SlipHopperEnv


def test_dotted_and_bare_keys_are_the_same_override() -> None:
    dotted = load_hopper_config(None, {"env.max_hops": 7, "hopper.mass_kg": 40.0})
    bare = load_hopper_config(None, {"max_hops": 7, "mass_kg": 40.0})
    assert dotted == bare and dotted.env.max_hops == 7 and dotted.hopper.mass_kg == 40.0
    assert SlipHopperEnv(**{"env.max_hops": 3}).config.env.max_hops == 3  # gym.make keywords take them too


def test_the_strategy_comes_from_the_paper_config_and_is_overridable_as_a_section() -> None:
    from slip_model.params import StrategyConfig

    assert load_hopper_config().strategy == StrategyConfig()
    changed = load_hopper_config(None, {"strategy.stance_time_specified_s": 0.25})
    assert changed.strategy.stance_time_specified_s == 0.25
    whole = load_hopper_config(None, {"strategy": StrategyConfig(theta_max_deg=(15.0, 25.0))})
    assert whole.strategy.theta_max_deg == (15.0, 25.0)


def test_a_strategy_section_in_the_hopper_file_is_an_error(tmp_path: Path) -> None:
    """The strategy has one place (configs/paper.yaml): the hopper file must not hold a second one."""
    bad = tmp_path / "hopper.yaml"
    bad.write_text("strategy:\n  stance_time_min_s: 0.05\n")
    with pytest.raises(ConfigError, match=r"hopper.yaml: unknown section\(s\) 'strategy'"):
        load_hopper_config(bad)


def test_paper_values() -> None:
    hopper = HopperConfig()
    assert hopper.mass_kg == 30.0
    assert hopper.leg_mass_kg == pytest.approx(1.5)
    assert hopper.segment_mass_kg == pytest.approx(0.75)
    assert hopper.leg_rest_length_m == 0.6
    assert hopper.leg_damping_n_s_per_m == 10.0
    assert hopper.hip_damping_n_m_s_per_rad == pytest.approx(1e-6 * 180 / math.pi)
    assert 0.75 <= hopper.friction_coefficient <= 0.8


def test_kwargs_override_yaml_defaults() -> None:
    env = SlipHopperEnv(max_hops=7, mass_kg=40.0, leg_rest_length_m=0.7, swing_kp_n_m_per_rad=200.0)
    assert env.config.env.max_hops == 7
    assert env.config.hopper.mass_kg == 40.0
    assert env.config.controller.swing_kp_n_m_per_rad == 200.0
    torso = env.sim.ids.torso_body
    assert env.sim.model.body_mass[torso] == pytest.approx(40.0)


def test_unknown_kwarg_is_named() -> None:
    with pytest.raises(ConfigError, match="'stifness_max'"):
        SlipHopperEnv(stifness_max=1.0)


def test_bad_override_value_is_named() -> None:
    with pytest.raises(ConfigError, match="max_hops"):
        SlipHopperEnv(max_hops=0)


def test_config_path_is_used(tmp_path: Path) -> None:
    path = tmp_path / "h.yaml"
    path.write_text("env:\n  max_hops: 3\n")
    assert SlipHopperEnv(config_path=path).config.env.max_hops == 3
    bad = tmp_path / "bad.yaml"
    bad.write_text("env:\n  max_hop: 3\n")
    with pytest.raises(ConfigError, match="'max_hop'"):
        SlipHopperEnv(config_path=bad)


def test_a_hop_has_a_bounded_number_of_physics_steps() -> None:
    import pytest

    from slip_env.config import MAX_STEPS_PER_HOP

    # 2 s / 20 us = 100,000 steps per hop: a hop that never reaches its apex would take tens of seconds
    with pytest.raises(ValueError, match=r"apex_time_cap_s / timestep_s must be <= 50000"):
        SlipHopperEnv(timestep_s=2e-5, contact_timeconst_s=1e-4)
    env = SlipHopperEnv(timestep_s=1e-4, contact_timeconst_s=2e-4, apex_time_cap_s=5.0)
    assert env.config.env.apex_time_cap_s / env.config.hopper.timestep_s <= MAX_STEPS_PER_HOP


def test_every_field_of_the_env_config_is_documented_where_it_is_declared() -> None:
    """A docstring under each field (what the env page's Arguments table shows), one per field, none stale."""
    import dataclasses

    from slip_env.config import ControllerConfig, EnvConfig, SlipHopperConfig
    from slip_env.disturbances import DisturbanceConfig
    from slip_model.params import RobotConfig, StrategyConfig, field_docs

    for cls in (HopperConfig, ControllerConfig, EnvConfig, DisturbanceConfig, SlipHopperConfig, StrategyConfig,
                RobotConfig):
        docs = field_docs(cls)
        assert list(docs) == [f.name for f in dataclasses.fields(cls)], cls.__name__
        assert all(doc.strip() for doc in docs.values()), cls.__name__
