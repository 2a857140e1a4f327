"""Configuration of ``SlipHopper-v0``: the physical hopper, its low-level controller and the env.

Three frozen parameter dataclasses, one per YAML section of ``configs/hopper.yaml`` and one module each
(their Python defaults are the one source of defaults, every field documented where it is declared; the
file overrides them), and :class:`SlipHopperConfig`, which adds the disturbances
(:class:`~slip_env.disturbances.DisturbanceConfig`) and the paper's touchdown ``strategy`` (read from
``configs/paper.yaml``, its one place):

* :class:`HopperConfig` (``hopper``, :mod:`slip_env.config.hopper`): the MuJoCo model (masses, lengths,
  joints, contact, timestep);
* :class:`ControllerConfig` (``controller``, :mod:`slip_env.config.controller`): gains and limits of the
  in-hop three-part controller;
* :class:`EnvConfig` (``env``, :mod:`slip_env.config.env`): action bounds, reward weights, termination
  thresholds, targets.

All of them are imported from here (``from slip_env.config import HopperConfig``).

SI units throughout; the one exception is ``hip_damping_n_m_s_per_deg`` (the paper's unit), whose
SI value is the property :attr:`HopperConfig.hip_damping_n_m_s_per_rad`.

Every numeric key has a physical range (:data:`~slip_env.config.hopper.HOPPER_BOUNDS`,
:data:`~slip_env.config.controller.CONTROLLER_BOUNDS`, :data:`~slip_env.config.env.ENV_BOUNDS`); a value
outside it, from YAML or as an env keyword, raises :class:`slip_common.config.ConfigError` naming the key and
the range.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from slip_common.config import (
    CONFIG_DIR,
    apply_overrides,
    check_sections,
    from_mapping,
    load_section,
    load_yaml,
    require,
)
from slip_env.config.controller import APEX_LAWS, CONTROLLER_BOUNDS, ControllerConfig
from slip_env.config.env import ENV_BOUNDS, EnvConfig
from slip_env.config.hopper import FRICTION_CONES, HOPPER_BOUNDS, INTEGRATORS, HopperConfig
from slip_env.disturbances import DisturbanceConfig
from slip_model.params import StrategyConfig, parameters

__all__ = [
    "APEX_LAWS",
    "CONTROLLER_BOUNDS",
    "DEFAULT_CONFIG_PATH",
    "ENV_BOUNDS",
    "FILE_SECTIONS",
    "FRICTION_CONES",
    "HOPPER_BOUNDS",
    "INTEGRATORS",
    "MAX_STEPS_PER_HOP",
    "STRATEGY_CONFIG_PATH",
    "ControllerConfig",
    "EnvConfig",
    "HopperConfig",
    "SlipHopperConfig",
    "load_hopper_config",
]

#: The env's default YAML file (present in a source checkout): overrides of the Python defaults.
DEFAULT_CONFIG_PATH = CONFIG_DIR / "hopper.yaml"
#: Largest ``apex_time_cap_s / timestep_s``: a hop that never reaches its apex stops within this many steps.
MAX_STEPS_PER_HOP = 50_000


@parameters
class SlipHopperConfig:
    """Everything :class:`slip_env.hopper.SlipHopperEnv` is built from: the three sections of
    ``configs/hopper.yaml`` and the paper's touchdown ``strategy`` (from ``configs/paper.yaml``)."""

    hopper: HopperConfig = dataclasses.field(default_factory=HopperConfig)
    """The robot (section ``hopper``)."""
    controller: ControllerConfig = dataclasses.field(default_factory=ControllerConfig)
    """Its in-hop controller (section ``controller``)."""
    env: EnvConfig = dataclasses.field(default_factory=EnvConfig)
    """The env's bounds, reward, terminations and rendering (section ``env``)."""
    disturbances: DisturbanceConfig = dataclasses.field(default_factory=DisturbanceConfig)
    """The world's disturbances, all off by default (section ``disturbances``)."""
    strategy: StrategyConfig = dataclasses.field(default_factory=StrategyConfig)
    """The paper's touchdown strategy (``configs/paper.yaml``)."""

    def __post_init__(self) -> None:
        # The stance is stepped (and read) one physics step at a time: bound a hop's step count, hence
        # its wall time, whatever the timestep and the apex time cap (no hop may hang a caller).
        steps = self.env.apex_time_cap_s / self.hopper.timestep_s
        require(
            steps <= MAX_STEPS_PER_HOP,
            f"apex_time_cap_s / timestep_s must be <= {MAX_STEPS_PER_HOP} physics steps per hop, got "
            f"{self.env.apex_time_cap_s:g} s / {self.hopper.timestep_s:g} s = {steps:.0f}",
        )


#: The sections of the env's YAML file (``configs/hopper.yaml``).
FILE_SECTIONS = ("hopper", "controller", "env", "disturbances")
#: The file the env's ``strategy`` section comes from: the paper's strategy has one place, ``configs/paper.yaml``.
STRATEGY_CONFIG_PATH = CONFIG_DIR / "paper.yaml"


def load_hopper_config(path: str | Path | None = None, overrides: Mapping[str, Any] | None = None) -> SlipHopperConfig:
    """The env's config: the Python defaults, then ``path``'s sections, the paper's strategy, then ``overrides``.

    Args:
        path: a YAML file with sections ``hopper``, ``controller``, ``env`` (default ``configs/hopper.yaml``
            where present). The ``strategy`` section is read from ``configs/paper.yaml`` (its one place).
        overrides: ``section.key`` keys (``env.max_hops``, the syntax of the command line), bare keys of
            exactly one section (``max_hops``), or a section name with a mapping (``strategy={...}``).

    Raises:
        ConfigError: an unknown section or key, or a bad value, naming the file (or ``SlipHopperEnv
            options``) and the dotted key.
    """
    if path is None:
        path = DEFAULT_CONFIG_PATH if DEFAULT_CONFIG_PATH.is_file() else None
    data: dict[str, Any] = {}
    if path is not None:
        check_sections(path, FILE_SECTIONS)
        data = load_yaml(path)
    if STRATEGY_CONFIG_PATH.is_file():
        strategy = load_section(StrategyConfig, STRATEGY_CONFIG_PATH, "strategy")
        data["strategy"] = {f.name: getattr(strategy, f.name) for f in dataclasses.fields(strategy)}
    config = from_mapping(SlipHopperConfig, data, str(path) if path is not None else "defaults")
    return apply_overrides(config, overrides, "SlipHopperEnv options")
