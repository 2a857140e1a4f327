"""The ``study`` section of ``configs/paper.yaml``: what the numerical stiffness study sweeps."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from slip_common.config import load_sections_file, require
from slip_env.config import HopperConfig, load_hopper_config
from slip_model.params import Integer, Real, RobotConfig, StrategyConfig, parameters


@parameters
class StudyConfig:
    """Sweeps of the paper's Figures 5 and 6. SI units; keys ending in ``_deg`` are degrees.

    The speed sweep runs twice: with the strategy's touchdown angle per speed
    (:func:`slip_model.strategy.touchdown_plan`) and with ``fixed_touchdown_angle_deg``.
    ``error_bands_m_per_s`` are inclusive ``[low, high]`` speed bands of the error table.
    """

    vertical_speed_m_per_s: Real = -1.0
    forward_speed_range_m_per_s: tuple[Real, Real] = (1.0, 15.0)
    forward_speed_count: Integer = 15
    fixed_touchdown_angle_deg: Real = 30.0
    angle_sweep_range_deg: tuple[Real, Real] = (10.0, 35.0)
    angle_sweep_count: Integer = 26
    angle_sweep_speeds_m_per_s: tuple[Real, ...] = (3.0, 6.0, 10.0, 15.0)
    vertical_sweep_range_m_per_s: tuple[Real, Real] = (-3.0, -0.25)
    vertical_sweep_count: Integer = 12
    vertical_sweep_forward_speed_m_per_s: Real = 10.0
    vertical_sweep_angle_deg: Real = 30.0
    newton_rtol: Real = 1e-6
    error_bands_m_per_s: tuple[tuple[Real, Real], ...] = ((1.0, 3.0), (4.0, 9.0), (10.0, 15.0))

    def __post_init__(self) -> None:
        require(self.vertical_speed_m_per_s <= 0, "vertical_speed_m_per_s must be <= 0 (downward)")
        low, high = self.forward_speed_range_m_per_s
        require(0 < low <= high, "forward_speed_range_m_per_s must be [low, high] with 0 < low <= high")
        require(self.forward_speed_count >= 1, "forward_speed_count must be >= 1")
        require(0 < self.fixed_touchdown_angle_deg < 90, "fixed_touchdown_angle_deg must be in (0, 90)")
        low, high = self.angle_sweep_range_deg
        require(0 < low <= high < 90, "angle_sweep_range_deg must be [low, high] inside (0, 90)")
        require(self.angle_sweep_count >= 1, "angle_sweep_count must be >= 1")
        require(all(s > 0 for s in self.angle_sweep_speeds_m_per_s), "angle_sweep_speeds_m_per_s must be > 0")
        low, high = self.vertical_sweep_range_m_per_s
        require(low <= high <= 0, "vertical_sweep_range_m_per_s must be [low, high] with low <= high <= 0")
        require(self.vertical_sweep_count >= 1, "vertical_sweep_count must be >= 1")
        require(self.vertical_sweep_forward_speed_m_per_s > 0, "vertical_sweep_forward_speed_m_per_s must be > 0")
        require(0 < self.vertical_sweep_angle_deg < 90, "vertical_sweep_angle_deg must be in (0, 90)")
        require(0 < self.newton_rtol < 0.1, "newton_rtol must be in (0, 0.1)")
        require(
            len(self.error_bands_m_per_s) >= 1 and all(a <= b for a, b in self.error_bands_m_per_s),
            "error_bands_m_per_s must be a non-empty list of [low, high] with low <= high",
        )

    @property
    def forward_speeds_m_per_s(self) -> tuple[float, ...]:
        return tuple(float(v) for v in np.linspace(*self.forward_speed_range_m_per_s, self.forward_speed_count))

    @property
    def angle_sweep_rad(self) -> tuple[float, ...]:
        low, high = (math.radians(d) for d in self.angle_sweep_range_deg)
        return tuple(float(v) for v in np.linspace(low, high, self.angle_sweep_count))

    @property
    def vertical_sweep_m_per_s(self) -> tuple[float, ...]:
        return tuple(float(v) for v in np.linspace(*self.vertical_sweep_range_m_per_s, self.vertical_sweep_count))


@parameters
class StudyInputs:
    """Everything the study reads: the robot, the touchdown strategy and the sweeps."""

    robot: RobotConfig = dataclasses.field(default_factory=RobotConfig)
    strategy: StrategyConfig = dataclasses.field(default_factory=StrategyConfig)
    study: StudyConfig = dataclasses.field(default_factory=StudyConfig)


@parameters
class PaperFile:
    """The sections of ``configs/paper.yaml``: the paper's touchdown strategy and the study's sweeps."""

    strategy: StrategyConfig = dataclasses.field(default_factory=StrategyConfig)
    study: StudyConfig = dataclasses.field(default_factory=StudyConfig)


def load_paper_file(path: str | Path | None = None, overrides: Mapping[str, Any] | None = None) -> PaperFile:
    """``strategy`` and ``study``: the Python defaults, then ``path``'s sections, then ``section.key`` overrides.

    Raises:
        ConfigError: an unknown section or key or a bad value, naming the file (or the command line) and key.
    """
    return load_sections_file(PaperFile, path, overrides)


def study_robot(hopper: HopperConfig) -> RobotConfig:
    """The study's point-mass runner: the hopper's body mass, leg rest length and gravity (the paper's Table 1).

    Why the body mass and not the sprung mass the env's policies plan with: the paper's SLIP model is a
    point mass on a massless leg, and its Table 1 gives the body.
    """
    return RobotConfig(hopper.mass_kg, hopper.leg_rest_length_m, hopper.gravity_m_per_s2)


def load_study_inputs(path: str | Path | None = None, overrides: Mapping[str, Any] | None = None) -> StudyInputs:
    """The study's inputs: ``strategy`` and ``study`` from ``path`` (:func:`load_paper_file`), the robot from
    the hopper config (``configs/hopper.yaml``, the robot's one place).

    ``overrides`` are ``section.key`` keys of ``strategy``, ``study`` or ``hopper`` (the robot).
    """
    overrides = dict(overrides or {})
    hopper_overrides = {k: v for k, v in overrides.items() if str(k).startswith("hopper.")}
    paper = load_paper_file(path, {k: v for k, v in overrides.items() if k not in hopper_overrides})
    hopper = load_hopper_config(None, hopper_overrides).hopper
    return StudyInputs(robot=study_robot(hopper), strategy=paper.strategy, study=paper.study)
