"""Typed, validated configuration: YAML files -> frozen parameter dataclasses (pydantic v2).

Every layer owns the parameter dataclasses of its own sections (built with
:func:`slip_model.params.parameters`: the SLIP model owns ``robot`` and ``strategy``, the env owns
``hopper``/``controller``/``env``, the agents own ``ppo``/``training``/``residual``); this module holds
the one strict loader they all share, so that a broken config fails the same way everywhere: with the
file, the dotted key and what was wrong. The Python defaults are the one source of defaults; a YAML
file overrides any subset of them.

Values are SI inside; a key ending in ``_deg`` is the one place degrees are allowed, and the
dataclass exposes the radian value as a property.
"""

from __future__ import annotations

import dataclasses
import typing
from collections.abc import Mapping
from pathlib import Path
from typing import Any, TypeVar

import yaml
from pydantic import TypeAdapter, ValidationError

from slip_model.params import ConfigError, describe_validation_error, require, unknown_keys_message

__all__ = [
    "CONFIG_DIR",
    "ConfigError",
    "check_sections",
    "default_config_path",
    "from_mapping",
    "load_section",
    "load_yaml",
    "replace_checked",
    "require",
    "unknown_keys_message",
]

T = TypeVar("T")

#: The repository's ``configs/`` folder (present in a source checkout, not in a wheel).
CONFIG_DIR = Path(__file__).resolve().parent.parent / "configs"


def default_config_path(name: str) -> Path | None:
    """``configs/<name>`` of a source checkout, or None where it is absent (an installed wheel).

    None means "the dataclass defaults", which equal the shipped YAML files (the tests check it).
    """
    path = CONFIG_DIR / name
    return path if path.is_file() else None


def load_yaml(path: str | Path) -> dict[str, Any]:
    """Read a YAML file that must hold a mapping; errors name the file and the problem."""
    path = Path(path)
    if not path.is_file():
        raise ConfigError(f"config file not found: {path}")
    try:
        data = yaml.safe_load(path.read_text())
    except yaml.YAMLError as exc:
        raise ConfigError(f"config file {path} is not valid YAML: {exc}") from exc
    if data is None:
        return {}
    if not isinstance(data, Mapping):
        raise ConfigError(f"config file {path} must hold a mapping at top level, got {type(data).__name__}")
    return dict(data)


def _plain_sequences(value: Any) -> Any:
    """YAML lists as tuples, recursively (every sequence parameter is a tuple)."""
    if isinstance(value, Mapping):
        return {key: _plain_sequences(item) for key, item in value.items()}
    if isinstance(value, list | tuple):
        return tuple(_plain_sequences(item) for item in value)
    return value


def from_mapping(cls: type[T], mapping: Any, where: str = "config") -> T:
    """Build the parameter dataclass ``cls`` from ``mapping``, validated by pydantic.

    Missing keys take the class default (the one source of defaults). Unknown keys, ill-typed and
    out-of-range values raise :class:`ConfigError` naming ``where`` and the dotted key, for example
    ``configs/hopper.yaml: env.max_hops: max_hops must be in [1, 1e+07], got 0``.
    """
    if not isinstance(mapping, Mapping):
        raise ConfigError(f"{where}: expected a mapping, got {mapping!r}")
    try:
        return TypeAdapter(cls).validate_python(_plain_sequences(mapping))
    except ValidationError as exc:
        raise ConfigError(describe_validation_error(exc, cls, where)) from None


def check_sections(path: str | Path, known: typing.Iterable[str]) -> None:
    """Raise :class:`ConfigError` if the YAML file at ``path`` has a top-level section not in ``known``.

    Why: a typo such as ``evaluaton:`` would otherwise be ignored and the defaults run silently.
    """
    known = sorted(known)
    unknown = set(load_yaml(path)) - set(known)
    if unknown:
        raise ConfigError(unknown_keys_message(str(path), unknown, known, what="section"))


def load_section(cls: type[T], path: str | Path, section: str, *, required: bool = False) -> T:
    """Load one top-level ``section`` of the YAML file at ``path`` into ``cls``."""
    data = load_yaml(path)
    if section not in data:
        if required:
            raise ConfigError(f"{path}: missing section {section!r}")
        return cls()
    return from_mapping(cls, data[section], f"{path}: {section}")


def replace_checked(instance: T, overrides: Mapping[str, Any], where: str) -> T:
    """Return ``instance`` with ``overrides`` applied, validated as strictly as a YAML file."""
    merged = {f.name: getattr(instance, f.name) for f in dataclasses.fields(instance) if f.init}
    unknown = set(overrides) - set(merged)
    if unknown:
        raise ConfigError(unknown_keys_message(where, unknown, merged))
    merged.update(overrides)
    return from_mapping(type(instance), merged, where)


