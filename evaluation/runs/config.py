"""``configs/evaluation.yaml``: the analytic policies' gains (``policy``) and the evaluation (``evaluation``)."""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from baselines.policies import PolicyConfig
from evaluation.shared.metrics import MetricSettings
from slip_common.config import load_sections_file, require
from slip_model.params import Integer, Real, Text, parameters

#: The top-level sections an evaluation YAML may hold (the policy gains and the evaluation itself).
SECTIONS = ("policy", "evaluation")


@parameters
class EvaluationConfig:
    """What ``slip-bench evaluate`` runs by default.

    Seeds ``first_seed .. first_seed + seeds - 1`` are the evaluation seeds; training uses others.
    """

    policies: tuple[Text, ...] = ("tmm", "hmm", "numerical", "table", "raibert")
    profile: Text = "paper"
    seeds: Integer = 3
    first_seed: Integer = 0
    workers: Integer = 2
    settle_hops: Integer = 8
    steady_window_hops: Integer = 5
    top_speed_tolerance: Real = 0.1

    def __post_init__(self) -> None:
        require(len(self.policies) >= 1, "policies must name at least one policy")
        require(self.seeds >= 1, f"seeds must be >= 1, got {self.seeds}")
        require(self.first_seed >= 0, f"first_seed must be >= 0, got {self.first_seed}")
        require(self.workers >= 1, f"workers must be >= 1, got {self.workers}")
        require(self.settle_hops >= 0, "settle_hops must be >= 0")
        require(self.steady_window_hops >= 1, "steady_window_hops must be >= 1")
        require(0 < self.top_speed_tolerance < 1, "top_speed_tolerance must be in (0, 1)")

    @property
    def metric_settings(self) -> MetricSettings:
        return MetricSettings(self.settle_hops, self.steady_window_hops, self.top_speed_tolerance)


@parameters
class EvaluationFile:
    """The whole of an evaluation YAML: one loader, one owner per section."""

    policy: PolicyConfig = dataclasses.field(default_factory=PolicyConfig)
    evaluation: EvaluationConfig = dataclasses.field(default_factory=EvaluationConfig)


def load_evaluation_file(path: str | Path | None = None, overrides: Mapping[str, Any] | None = None) -> EvaluationFile:
    """The Python defaults, then ``path``'s sections, then ``section.key`` ``overrides`` (``policy.kp_m_per_m_per_s``).

    Raises:
        ConfigError: an unknown section or key or a bad value, naming the file (or the command line) and key.
    """
    return load_sections_file(EvaluationFile, path, overrides)


def load_evaluation_config(path: str | Path | None = None) -> EvaluationConfig:
    """The ``evaluation`` section of ``path`` (:func:`load_evaluation_file`)."""
    return load_evaluation_file(path).evaluation
