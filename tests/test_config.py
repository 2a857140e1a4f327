"""The strict YAML loader (pydantic): shipped files load, bad files and values fail by file and dotted key."""

from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest

from evaluation.study.study_config import load_paper_file, load_study_inputs
from slip_common.config import ConfigError, from_mapping, nest_overrides, parse_override, replace_checked
from slip_model.params import RobotConfig, StrategyConfig


def test_paper_values() -> None:
    robot, cfg = RobotConfig(), load_paper_file()
    assert robot.mass_kg == 30.0
    assert robot.leg_rest_length_m == 0.6
    assert cfg.strategy.stance_time_specified_s == 0.2
    assert cfg.strategy.stance_time_min_s == 0.07
    assert cfg.strategy.theta_max_deg == (15.0, 30.0)


def test_missing_file_is_named(tmp_path: Path) -> None:
    missing = tmp_path / "nope.yaml"
    with pytest.raises(ConfigError, match="nope.yaml"):
        load_paper_file(missing)


def test_broken_yaml_is_named(tmp_path: Path) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text("strategy: [unclosed\n")
    with pytest.raises(ConfigError, match="not valid YAML"):
        load_paper_file(bad)


def test_unknown_key_is_named(tmp_path: Path) -> None:
    bad = tmp_path / "typo.yaml"
    bad.write_text("strategy:\n  stance_time_min: 0.1\n")
    with pytest.raises(ConfigError, match=r"typo.yaml: strategy: unknown key\(s\) 'stance_time_min'"):
        load_paper_file(bad)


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


@pytest.mark.parametrize(
    ("text", "key", "value"),
    [("env.max_hops=50", "env.max_hops", 50), ("policy.kp_m_per_m_per_s=0.1", "policy.kp_m_per_m_per_s", 0.1),
     ("strategy.theta_max_deg=[15, 25]", "strategy.theta_max_deg", [15, 25]), ("a.b=tmm", "a.b", "tmm")],
)
def test_an_override_is_section_key_equals_a_yaml_value(text: str, key: str, value) -> None:
    assert parse_override(text) == (key, value)


@pytest.mark.parametrize("text", ["max_hops=5", "env.max_hops", "=3"])
def test_a_malformed_override_is_named(text: str) -> None:
    with pytest.raises(ConfigError, match="section.key=value"):
        parse_override(text)


def test_overrides_nest_by_section_and_reject_unknown_keys() -> None:
    sections = {"env": ["max_hops", "fall_height_m"], "hopper": ["mass_kg"], "strategy": ["stance_time_min_s"]}
    nested = nest_overrides({"env.max_hops": 5, "mass_kg": 40.0, "strategy": {"stance_time_min_s": 0.05}}, sections,
                            "here")
    assert nested == {"env": {"max_hops": 5}, "hopper": {"mass_kg": 40.0}, "strategy": {"stance_time_min_s": 0.05}}
    with pytest.raises(ConfigError, match=r"here: env: unknown key\(s\) 'max_hop'; known keys: fall_height_m, max_"):
        nest_overrides({"env.max_hop": 5}, sections, "here")
    with pytest.raises(ConfigError, match=r"here: unknown section\(s\) 'envv'; known sections: env, hopper"):
        nest_overrides({"envv.max_hops": 5}, sections, "here")
    with pytest.raises(ConfigError, match=r"here: unknown option\(s\) 'max_hop'"):
        nest_overrides({"max_hop": 5}, sections, "here")


def test_a_bad_value_names_the_file_and_the_dotted_key(tmp_path: Path) -> None:
    bad = tmp_path / "paper.yaml"
    bad.write_text("study:\n  forward_speed_count: 2.5\n")
    with pytest.raises(ConfigError, match=r"paper.yaml: study.forward_speed_count: Input should be a valid integer"):
        load_paper_file(bad)


def test_an_edited_yaml_value_takes_effect_over_the_python_default(tmp_path: Path) -> None:
    """The shipped YAML files are user-editable overrides of the one source of defaults, the Python models."""
    edited = tmp_path / "paper.yaml"
    edited.write_text("strategy:\n  stance_time_specified_s: 0.25\n")
    paper = load_paper_file(edited)
    assert paper.strategy.stance_time_specified_s == 0.25
    assert paper.strategy.stance_time_min_s == StrategyConfig().stance_time_min_s  # the rest stays default
    assert paper.study == load_paper_file().study


def test_the_study_takes_its_robot_from_the_hopper_and_overrides_from_the_command_line() -> None:
    inputs = load_study_inputs(None, {"hopper.mass_kg": 40.0, "study.forward_speed_count": 3})
    assert inputs.robot == RobotConfig(mass_kg=40.0)
    assert inputs.study.forward_speed_count == 3
    with pytest.raises(ConfigError, match=r"command line: study: unknown key\(s\) 'nope'"):
        load_study_inputs(None, {"study.nope": 1})


def _loaders() -> dict[str, list[tuple[str, Callable[[Path], Any]]]]:
    """Every shipped YAML file: (section, the loaded object of that section) for each of its sections."""
    from agents.config import load_training_config
    from baselines.policies import load_policy_config
    from evaluation.rl_benchmark.benchmark_config import load_benchmark_config
    from evaluation.rl_benchmark.robust_config import load_robust_track
    from evaluation.robustness.robustness_config import load_robustness_file
    from evaluation.runs.config import load_evaluation_config
    from evaluation.sweep.sweep_config import load_sweep_file
    from slip_env.config import load_hopper_config

    def sections(load: Callable[[Path], Any], *names: str) -> list[tuple[str, Callable[[Path], Any]]]:
        return [(name, lambda path, name=name: getattr(load(path), name)) for name in names]

    training = sections(load_training_config, "ppo", "sac", "learner", "training", "residual", "robots",
                        "randomization", "curriculum", "observation")
    return {
        "paper.yaml": sections(load_paper_file, "strategy", "study"),
        "hopper.yaml": sections(load_hopper_config, "hopper", "controller", "env", "disturbances"),
        "evaluation.yaml": [("policy", load_policy_config), ("evaluation", load_evaluation_config)],
        "ppo_residual.yaml": training,
        "ppo_scratch.yaml": training,
        "sac_residual.yaml": training,
        "ppo_generalist.yaml": training,
        "ppo_robust.yaml": training,
        "ppo_scratch_robust.yaml": training,
        "sweep.yaml": sections(load_sweep_file, "sweep"),
        "generalist_validation_sweep.yaml": sections(load_sweep_file, "sweep"),
        "robustness.yaml": sections(load_robustness_file, "robustness"),
        "robustness_full.yaml": sections(load_robustness_file, "robustness"),
        "robustness_blind.yaml": sections(load_robustness_file, "robustness"),
        "robustness_blind_rough.yaml": sections(load_robustness_file, "robustness"),
        "robustness_blind_field.yaml": sections(load_robustness_file, "robustness"),
        "rl_benchmark.yaml": [("rl_benchmark", load_benchmark_config),
                              ("quick", lambda path: load_benchmark_config(path, quick=True))],
        "rl_benchmark_robust.yaml": [("robust_track", lambda path: load_robust_track(path).track),
                                     ("quick", lambda path: load_robust_track(path, quick=True).track)],
    }


def _same(loaded: Any, written: Any) -> bool:
    if isinstance(written, list):
        return isinstance(loaded, (list, tuple)) and len(loaded) == len(written) and all(
            _same(a, b) for a, b in zip(loaded, written, strict=True))
    if isinstance(written, dict):
        return all(_same(getattr(loaded, k, loaded.get(k) if isinstance(loaded, dict) else None), v)
                   for k, v in written.items())
    return loaded == written


def test_every_shipped_yaml_file_loads_with_the_values_it_writes(configs_dir: Path) -> None:
    """Each file of configs/ has a loader, and every key it writes reaches the loaded config unchanged
    (read back independently with yaml.safe_load)."""
    import yaml

    loaders = _loaders()
    assert sorted(loaders) == sorted(p.name for p in configs_dir.glob("*.yaml")), "a shipped file without a test"
    checked = 0
    for name, section_loaders in loaders.items():
        written = yaml.safe_load((configs_dir / name).read_text())
        for section, load in section_loaders:
            loaded = load(configs_dir / name)
            for key, value in (written.get(section) or {}).items():
                assert _same(getattr(loaded, key), value), f"{name}: {section}.{key} = {value!r} loads as " \
                                                           f"{getattr(loaded, key)!r}"
                checked += 1
        # The grids' env and policy overrides are empty in the shipped files (a value there needs a check here).
        unread = set(written) - {section for section, _ in section_loaders}
        assert unread <= {"env", "policy"} and not any(written[section] for section in unread), (name, unread)
    assert checked > 200, checked  # every file's keys, not a handful
