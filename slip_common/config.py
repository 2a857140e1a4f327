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
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any, TypeVar

import yaml
from pydantic import TypeAdapter, ValidationError

from slip_model.params import ConfigError, describe_validation_error, require, unknown_keys_message

__all__ = [
    "CONFIG_DIR",
    "add_override_argument",
    "Bounds",
    "check_override_sections",
    "check_range",
    "ConfigError",
    "check_sections",
    "default_config_path",
    "from_mapping",
    "load_section",
    "load_yaml",
    "merge_sections",
    "nest_overrides",
    "parse_override",
    "parse_overrides",
    "replace_checked",
    "require",
    "section_keys",
    "sections_of",
    "split_overrides",
    "unknown_keys_message",
]

T = TypeVar("T")

#: The repository's ``configs/`` folder (present in a source checkout, not in a wheel).
CONFIG_DIR = Path(__file__).resolve().parent.parent / "configs"


def default_config_path(name: str) -> Path | None:
    """``configs/<name>`` of a source checkout, or None where it is absent (an installed wheel).

    None means "the Python defaults" (the one source of defaults; the shipped files only override them).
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


def from_mapping(cls: type[T], mapping: Any, where: str = "config", at: tuple[str, ...] = ()) -> T:
    """Build the parameter dataclass ``cls`` from ``mapping``, validated by pydantic.

    Missing keys take the class default (the one source of defaults). Unknown keys, ill-typed and
    out-of-range values raise :class:`ConfigError` naming ``where`` (a file) and the dotted key (``at``,
    the location of ``cls`` in the file, then the key), for example
    ``configs/hopper.yaml: env: max_hops must be in [1, 1e+07], got 0``.
    """
    if not isinstance(mapping, Mapping):
        dotted = ".".join(at)
        raise ConfigError(f"{where}: {dotted + ': ' if dotted else ''}expected a mapping, got {mapping!r}")
    try:
        return TypeAdapter(cls).validate_python(_plain_sequences(mapping))
    except ValidationError as exc:
        raise ConfigError(describe_validation_error(exc, cls, where, at)) from None


def check_sections(path: str | Path, known: typing.Iterable[str]) -> None:
    """Raise :class:`ConfigError` if the YAML file at ``path`` has a top-level section not in ``known``.

    Why: a typo such as ``evaluaton:`` would otherwise be ignored and the defaults run silently.
    """
    known = sorted(known)
    unknown = set(load_yaml(path)) - set(known)
    if unknown:
        raise ConfigError(unknown_keys_message(str(path), unknown, known, what="section"))


def load_sections_file(cls: type[T], path: str | Path | None, overrides: Mapping[str, Any] | None = None) -> T:
    """A file of sections (``cls``'s fields): the Python defaults, then ``path``'s sections, then ``section.key``
    ``overrides``; ``path`` None: the defaults and the overrides.

    Raises :class:`ConfigError` naming the file (or the command line) and the key: an unknown section
    (a typo must not run the defaults silently), an unknown key or a bad value. Why one loader: every
    file of sections is read by the same steps, so each refuses bad input alike.
    """
    data: dict[str, Any] = {}
    if path is not None:
        check_sections(path, [f.name for f in dataclasses.fields(cls)])
        data = load_yaml(path)
    loaded = from_mapping(cls, data, str(path) if path is not None else "defaults")
    return apply_overrides(loaded, overrides)


def load_section(cls: type[T], path: str | Path, section: str, *, required: bool = False) -> T:
    """Load one top-level ``section`` of the YAML file at ``path`` into ``cls``."""
    data = load_yaml(path)
    if section not in data:
        if required:
            raise ConfigError(f"{path}: missing section {section!r}")
        return cls()
    return from_mapping(cls, data[section], str(path), (section,))


def replace_checked(instance: T, overrides: Mapping[str, Any], where: str) -> T:
    """Return ``instance`` with ``overrides`` applied, validated as strictly as a YAML file."""
    merged = {f.name: getattr(instance, f.name) for f in dataclasses.fields(instance) if f.init}
    unknown = set(overrides) - set(merged)
    if unknown:
        raise ConfigError(unknown_keys_message(where, unknown, merged))
    merged.update(overrides)
    return from_mapping(type(instance), merged, where)




#: ``(low, high, low_is_open)`` per numeric key: the physical range a value may take (units of the key's name).
Bounds = dict[str, tuple[float, float, bool]]


def check_range(config: Any, bounds: Bounds) -> None:
    """Raise :class:`ConfigError` naming the first key of ``config`` outside its range in ``bounds``.

    (A NaN is outside every range.) Every config section with physical ranges checks them with it.
    """
    for name, (low, high, low_is_open) in bounds.items():
        value = getattr(config, name)
        inside = (low < value if low_is_open else low <= value) and value <= high
        if not inside:
            opening = "(" if low_is_open else "["
            raise ConfigError(f"{name} must be in {opening}{low:g}, {high:g}], got {value!r}")


def parse_override(text: str) -> tuple[str, Any]:
    """One command-line override ``"section.key=value"`` -> ``("section.key", value)``.

    The value is read as YAML, as in a config file: ``0.1`` is a number, ``true`` a bool, ``[1, 2]`` a list,
    ``tmm`` a string. Why YAML: an override must mean exactly what the same line means in the file.
    """
    key, separator, value = text.partition("=")
    key = key.strip()
    if not separator or not key or "." not in key:
        raise ConfigError(f"override {text!r}: expected section.key=value (for example env.max_hops=50)")
    try:
        return key, yaml.safe_load(value)
    except yaml.YAMLError as exc:
        raise ConfigError(f"override {text!r}: the value is not valid YAML: {exc}") from exc


def nest_overrides(
    overrides: Mapping[str, Any], sections: Mapping[str, Iterable[str]], where: str
) -> dict[str, dict[str, Any]]:
    """Override keys -> ``{section: {key: value}}``, every key checked against ``sections`` (section -> its keys).

    A key is ``section.key`` (the one syntax shared by the command line and ``gym.make`` keywords), a
    bare ``key`` that exactly one section has (the ``gym.make`` shorthand), or a section name whose
    value is a mapping or that section's dataclass (a whole section at once). Unknown sections and keys
    raise :class:`ConfigError` naming ``where`` and the key.
    """
    sections = {name: set(keys) for name, keys in sections.items()}
    nested: dict[str, dict[str, Any]] = {}
    unknown = []
    for key, value in overrides.items():
        section, dot, name = str(key).partition(".")
        if dot:
            if section not in sections:
                raise ConfigError(unknown_keys_message(where, [section], sections, what="section") + f" (in {key!r})")
            if name not in sections[section]:
                raise ConfigError(unknown_keys_message(f"{where}: {section}", [name], sections[section]))
            nested.setdefault(section, {})[name] = value
        elif key in sections:
            if dataclasses.is_dataclass(value) and not isinstance(value, type):
                value = {f.name: getattr(value, f.name) for f in dataclasses.fields(value) if f.init}
            if not isinstance(value, Mapping):
                raise ConfigError(f"{where}: {key}: expected a mapping of its keys, got {value!r}")
            nested.setdefault(key, {}).update(value)
        else:
            owners = [s for s, keys in sections.items() if key in keys]
            if len(owners) != 1:
                unknown.append(key)
                continue
            nested.setdefault(owners[0], {})[key] = value
    if unknown:
        known = sorted({k for keys in sections.values() for k in keys} | set(sections))
        raise ConfigError(unknown_keys_message(where, unknown, known, what="option") + " (each also as section.key)")
    return nested


def section_keys(cls: Any) -> dict[str, list[str]]:
    """``{section: its keys}`` of a file-level parameter dataclass whose fields are the sections."""
    hints = typing.get_type_hints(cls)
    return {
        f.name: [g.name for g in dataclasses.fields(hints[f.name]) if g.init]
        for f in dataclasses.fields(cls)
        if dataclasses.is_dataclass(hints.get(f.name))
    }


def sections_of(config: Any) -> dict[str, dict[str, Any]]:
    """A file-level parameter dataclass as ``{section: {key: value}}`` (one level deep, values kept as they are)."""
    return {
        f.name: {g.name: getattr(getattr(config, f.name), g.name) for g in dataclasses.fields(getattr(config, f.name))}
        for f in dataclasses.fields(config)
    }


def merge_sections(base: Mapping[str, Any], nested: Mapping[str, Mapping[str, Any]]) -> dict[str, Any]:
    """``base`` (a file's sections) with ``nested`` overrides laid over it, key by key."""
    merged = {name: dict(value) if isinstance(value, Mapping) else value for name, value in base.items()}
    for section, values in nested.items():
        current = merged.get(section)
        merged[section] = {**(current if isinstance(current, Mapping) else {}), **values}
    return merged


def apply_overrides(config: T, overrides: Mapping[str, Any] | None, where: str = "command line") -> T:
    """``config`` (a file-level parameter dataclass) with ``section.key`` ``overrides`` laid over it and checked.

    The one override step every file loader shares. Raises :class:`ConfigError` naming ``where`` and the key.
    """
    if not overrides:
        return config
    cls = type(config)
    nested = nest_overrides(overrides, section_keys(cls), where)
    return from_mapping(cls, merge_sections(sections_of(config), nested), where)


def add_override_argument(parser: Any, sections: Iterable[str]) -> None:
    """Add the positional ``SECTION.KEY=VALUE`` overrides every ``slip-bench`` subcommand shares."""
    parser.add_argument(
        "overrides", nargs="*", default=[], metavar="SECTION.KEY=VALUE",
        help=f"override one config value, read as YAML (sections: {', '.join(sections)}; e.g. env.max_hops=50)",
    )


def parse_overrides(texts: Iterable[str]) -> dict[str, Any]:
    """Command-line ``section.key=value`` strings -> ``{"section.key": value}`` (:func:`parse_override`)."""
    return dict(parse_override(text) for text in texts)


def check_override_sections(overrides: Mapping[str, Any], sections: Iterable[str], where: str = "command line") -> None:
    """Raise :class:`ConfigError` if an override's section is none of ``sections`` (all that one command takes)."""
    sections = sorted(sections)
    for key in overrides:
        section = str(key).partition(".")[0]
        if section not in sections:
            raise ConfigError(unknown_keys_message(where, [section], sections, what="section") + f" (in {key!r})")


def split_overrides(overrides: Mapping[str, Any], sections: Iterable[str]) -> tuple[dict[str, Any], dict[str, Any]]:
    """``(those whose section is in sections, the rest)``: routes one command line to the files that own it."""
    sections = set(sections)
    mine = {k: v for k, v in overrides.items() if str(k).partition(".")[0] in sections}
    return mine, {k: v for k, v in overrides.items() if k not in mine}
