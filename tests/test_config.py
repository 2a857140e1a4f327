"""The strict YAML loader: defaults equal the shipped paper config, and bad files fail by name."""

from pathlib import Path

import pytest

from evaluation.study_config import load_paper_config
from slip_common.config import ConfigError, from_mapping, replace_checked
from slip_model.params import PaperConfig, RobotConfig, StrategyConfig


def test_paper_yaml_equals_dataclass_defaults(configs_dir: Path) -> None:
    assert load_paper_config(configs_dir / "paper.yaml") == PaperConfig()


def test_paper_values() -> None:
    cfg = PaperConfig()
    assert cfg.robot.mass_kg == 30.0
    assert cfg.robot.leg_rest_length_m == 0.6
    assert cfg.strategy.stance_time_specified_s == 0.2
    assert cfg.strategy.stance_time_min_s == 0.07
    assert cfg.strategy.theta_max_deg == (15.0, 30.0)


def test_missing_file_is_named(tmp_path: Path) -> None:
    missing = tmp_path / "nope.yaml"
    with pytest.raises(ConfigError, match="nope.yaml"):
        load_paper_config(missing)


def test_broken_yaml_is_named(tmp_path: Path) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text("robot: [unclosed\n")
    with pytest.raises(ConfigError, match="not valid YAML"):
        load_paper_config(bad)


def test_unknown_key_is_named(tmp_path: Path) -> None:
    bad = tmp_path / "typo.yaml"
    bad.write_text("robot:\n  mas_kg: 30\n")
    with pytest.raises(ConfigError, match="'mas_kg'"):
        load_paper_config(bad)


@pytest.mark.parametrize(
    ("mapping", "fragment"),
    [
        ({"mass_kg": -1.0}, "mass_kg"),
        ({"mass_kg": "heavy"}, "mass_kg"),
        ({"leg_rest_length_m": float("nan")}, "leg_rest_length_m"),
        ({"gravity_m_per_s2": True}, "gravity_m_per_s2"),
    ],
)
def test_bad_values_are_named(mapping: dict, fragment: str) -> None:
    with pytest.raises(ConfigError, match=fragment):
        from_mapping(RobotConfig, mapping, "robot")


def test_schedule_must_match_in_length() -> None:
    with pytest.raises(ConfigError, match="same non-zero length"):
        from_mapping(StrategyConfig, {"theta_max_deg": [15.0, 20.0, 30.0]}, "strategy")


def test_replace_checked_rejects_unknown_and_validates() -> None:
    robot = RobotConfig()
    assert replace_checked(robot, {"mass_kg": 40}, "robot").mass_kg == 40.0
    with pytest.raises(ConfigError, match="'legs'"):
        replace_checked(robot, {"legs": 2}, "robot")
    with pytest.raises(ConfigError, match="mass_kg"):
        replace_checked(robot, {"mass_kg": 0.0}, "robot")
