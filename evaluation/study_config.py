"""The ``study`` section of ``configs/paper.yaml``: what the numerical stiffness study sweeps."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np

from slip_common.config import check_sections, load_section, require
from slip_model.params import Integer, PaperConfig, Real, RobotConfig, StrategyConfig, parameters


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


def load_paper_config(path: str | Path | None = None) -> PaperConfig:
    """Load ``robot`` and ``strategy`` from ``path`` (default: the dataclass defaults, = paper.yaml)."""
    if path is None:
        return PaperConfig()
    return PaperConfig(
        robot=load_section(RobotConfig, path, "robot"),
        strategy=load_section(StrategyConfig, path, "strategy"),
    )


def load_study_inputs(path: str | Path | None = None) -> StudyInputs:
    """Load ``robot``, ``strategy`` and ``study`` from ``path`` (default: the dataclass defaults)."""
    if path is None:
        return StudyInputs()
    check_sections(path, ("robot", "strategy", "study"))  # a misspelt section must not fall back to defaults
    paper = load_paper_config(path)
    return StudyInputs(robot=paper.robot, strategy=paper.strategy, study=load_section(StudyConfig, path, "study"))
