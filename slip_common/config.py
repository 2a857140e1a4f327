"""Typed, validated configuration: YAML files -> frozen dataclasses.

Every layer of the project owns the dataclass of its own section (the stance models own
``robot`` and ``strategy`` here, the env owns ``hopper``/``env``, the agents own ``ppo``); this
module holds the one strict loader they all share, so that a broken config fails the same way
everywhere: with the file, the dotted key and what was wrong.

Values are SI inside; a key ending in ``_deg`` is the one place degrees are allowed, and the
dataclass exposes the radian value as a property.
"""

from __future__ import annotations

import dataclasses
import math
import types
import typing
from collections.abc import Mapping
from pathlib import Path
from typing import Any, TypeVar

import numpy as np
import yaml

T = TypeVar("T")

#: The repository's ``configs/`` folder (present in a source checkout, not in a wheel).
CONFIG_DIR = Path(__file__).resolve().parent.parent / "configs"


def default_config_path(name: str) -> Path | None:
    """``configs/<name>`` of a source checkout, or None where it is absent (an installed wheel).

    None means "the dataclass defaults", which equal the shipped YAML files (the tests check it).
    """
    path = CONFIG_DIR / name
    return path if path.is_file() else None


class ConfigError(ValueError):
    """A configuration file or mapping is missing, malformed, or holds a bad key or value."""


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


def _is_real(value: Any) -> bool:
    """A real number: Python or NumPy int/float, not a bool (NumPy's either), complex or string."""
    return isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, (bool, np.bool_))


def _check_value(value: Any, annotation: Any, where: str) -> Any:
    origin = typing.get_origin(annotation)
    if annotation is float:
        if not _is_real(value):
            raise ConfigError(f"{where}: expected a number, got {value!r}")
        if not math.isfinite(float(value)):
            raise ConfigError(f"{where}: must be finite, got {value!r}")
        return float(value)
    if annotation is int:
        if not isinstance(value, (int, np.integer)) or isinstance(value, (bool, np.bool_)):
            raise ConfigError(f"{where}: expected an integer, got {value!r}")
        return int(value)
    if annotation is bool:
        if not isinstance(value, bool):
            raise ConfigError(f"{where}: expected true or false, got {value!r}")
        return value
    if annotation is str:
        if not isinstance(value, str):
            raise ConfigError(f"{where}: expected a string, got {value!r}")
        return value
    if origin is tuple:
        args = typing.get_args(annotation)
        if not isinstance(value, (list, tuple)):
            raise ConfigError(f"{where}: expected a list, got {value!r}")
        if len(args) == 2 and args[1] is Ellipsis:
            return tuple(_check_value(v, args[0], f"{where}[{i}]") for i, v in enumerate(value))
        if len(value) != len(args):
            raise ConfigError(f"{where}: expected a list of {len(args)} values, got {len(value)}")
        return tuple(_check_value(v, a, f"{where}[{i}]") for i, (v, a) in enumerate(zip(value, args, strict=True)))
    if origin in (typing.Union, types.UnionType):
        args = typing.get_args(annotation)
        if value is None and type(None) in args:
            return None
        errors = []
        for arg in args:
            if arg is type(None):
                continue
            try:
                return _check_value(value, arg, where)
            except ConfigError as exc:
                errors.append(str(exc))
        raise ConfigError("; ".join(errors) or f"{where}: bad value {value!r}")
    if dataclasses.is_dataclass(annotation):
        return from_mapping(annotation, value, where)
    return value


def from_mapping(cls: type[T], mapping: Any, where: str = "config") -> T:
    """Build dataclass ``cls`` from ``mapping``; unknown keys and ill-typed values raise by name.

    Missing keys take the dataclass default. ``where`` is the dotted prefix used in messages
    (for example ``"configs/paper.yaml: strategy"``). After construction, the dataclass's own
    ``__post_init__`` checks ranges.
    """
    if not isinstance(mapping, Mapping):
        raise ConfigError(f"{where}: expected a mapping, got {mapping!r}")
    hints = typing.get_type_hints(cls)
    fields = {f.name: f for f in dataclasses.fields(cls) if f.init}
    unknown = sorted(set(mapping) - set(fields))
    if unknown:
        raise ConfigError(
            f"{where}: unknown key(s) {', '.join(repr(k) for k in unknown)}; "
            f"known keys: {', '.join(sorted(fields))}"
        )
    kwargs = {name: _check_value(value, hints[name], f"{where}.{name}") for name, value in mapping.items()}
    try:
        return cls(**kwargs)
    except ConfigError:
        raise
    except (TypeError, ValueError) as exc:
        raise ConfigError(f"{where}: {exc}") from exc


def require(condition: bool, message: str) -> None:
    """Raise :class:`ConfigError` with ``message`` unless ``condition`` holds (for ``__post_init__``)."""
    if not condition:
        raise ConfigError(message)


def check_sections(path: str | Path, known: typing.Iterable[str]) -> None:
    """Raise :class:`ConfigError` if the YAML file at ``path`` has a top-level section not in ``known``.

    Why: a typo such as ``evaluaton:`` would otherwise be ignored and the defaults run silently.
    """
    known = sorted(known)
    unknown = sorted(str(k) for k in set(load_yaml(path)) - set(known))
    if unknown:
        raise ConfigError(
            f"{path}: unknown section(s) {', '.join(repr(k) for k in unknown)}; known sections: {', '.join(known)}"
        )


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
    unknown = sorted(set(overrides) - set(merged))
    if unknown:
        raise ConfigError(
            f"{where}: unknown key(s) {', '.join(repr(k) for k in unknown)}; "
            f"known keys: {', '.join(sorted(merged))}"
        )
    merged.update(overrides)
    return from_mapping(type(instance), merged, where)


