"""The spring-mass runner's parameters and the paper's touchdown strategy, as frozen dataclasses.

Pure values with their physical ranges checked on construction (``ValueError`` naming the field);
reading them from YAML is :mod:`slip_common.config`'s job, which adds the file and dotted key.
"""

from __future__ import annotations

import dataclasses
import itertools
import math


def require(condition: bool, message: str) -> None:
    """Raise ``ValueError`` with ``message`` unless ``condition`` holds (for ``__post_init__``)."""
    if not condition:
        raise ValueError(message)


@dataclasses.dataclass(frozen=True)
class RobotConfig:
    """The spring-mass runner: point mass on a massless spring leg (the paper's Table 1)."""

    mass_kg: float = 30.0
    leg_rest_length_m: float = 0.6
    gravity_m_per_s2: float = 9.81

    def __post_init__(self) -> None:
        require(self.mass_kg > 0, f"mass_kg must be > 0, got {self.mass_kg}")
        require(self.leg_rest_length_m > 0, f"leg_rest_length_m must be > 0, got {self.leg_rest_length_m}")
        require(self.gravity_m_per_s2 > 0, f"gravity_m_per_s2 must be > 0, got {self.gravity_m_per_s2}")


@dataclasses.dataclass(frozen=True)
class StrategyConfig:
    """The paper's Figure 2 touchdown plan.

    ``theta_max`` (the largest touchdown angle allowed) is piecewise linear in the desired speed
    through the points (``theta_max_speeds_m_per_s``, ``theta_max_deg``), held flat outside them:
    15 deg at low speed rising to 30 deg by 3 m/s in the paper.
    """

    stance_time_specified_s: float = 0.2
    stance_time_min_s: float = 0.07
    theta_max_speeds_m_per_s: tuple[float, ...] = (1.0, 3.0)
    theta_max_deg: tuple[float, ...] = (15.0, 30.0)

    def __post_init__(self) -> None:
        require(self.stance_time_specified_s > 0, "stance_time_specified_s must be > 0")
        require(
            0 < self.stance_time_min_s <= self.stance_time_specified_s,
            "stance_time_min_s must be in (0, stance_time_specified_s]",
        )
        require(
            len(self.theta_max_speeds_m_per_s) == len(self.theta_max_deg) >= 1,
            "theta_max_speeds_m_per_s and theta_max_deg must be lists of the same non-zero length",
        )
        require(
            all(b > a for a, b in itertools.pairwise(self.theta_max_speeds_m_per_s)),
            "theta_max_speeds_m_per_s must be strictly increasing",
        )
        require(all(0 < d < 90 for d in self.theta_max_deg), "theta_max_deg values must be in (0, 90)")

    @property
    def theta_max_rad(self) -> tuple[float, ...]:
        return tuple(math.radians(d) for d in self.theta_max_deg)


@dataclasses.dataclass(frozen=True)
class PaperConfig:
    """The ``robot`` and ``strategy`` sections of ``configs/paper.yaml``."""

    robot: RobotConfig = dataclasses.field(default_factory=RobotConfig)
    strategy: StrategyConfig = dataclasses.field(default_factory=StrategyConfig)


