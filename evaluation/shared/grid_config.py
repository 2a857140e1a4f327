"""The config rules every grid job's YAML shares (``sweep.yaml``, ``robustness.yaml``): one wording of each error.

A grid job's file has a grid section (its own keys plus the shared ones checked here: the policies, the
seeds and hops of a cell, where the cells run), a ``policy`` section (the analytic policies' gains) and
an ``env`` section (``SlipHopperEnv`` keyword overrides for every cell). Why one home: the two jobs must
refuse the same bad value with the same message, and read the ``env`` section and the command line by
the same steps.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any, TypeVar

from baselines.policies import PolicyConfig, load_policy_config
from slip_common.config import (
    ConfigError,
    check_sections,
    load_section,
    load_yaml,
    replace_checked,
    require,
    split_overrides,
    unknown_keys_message,
)
from slip_model.params import Text, parameters

T = TypeVar("T")

#: Where a grid job's cells may run (:mod:`evaluation.shared.backends`).
BACKENDS = ("local", "ray")
#: Largest hops per cell: a cell is one episode on one core, and its wall time must stay bounded.
MAX_HOPS_PER_CELL = 10_000


class GridSection:
    """What a grid section (a parameter dataclass with ``seeds`` and ``first_seed``) offers besides its keys."""

    @property
    def seed_values(self) -> range:
        """The seeds of every cell: ``seeds`` of them from ``first_seed``."""
        return range(self.first_seed, self.first_seed + self.seeds)  # type: ignore[attr-defined]


@parameters
class GridFile:
    """A loaded grid job's YAML but its grid section (which each job's subclass adds as a field).

    ``env``: the nominal robot's ``SlipHopperEnv`` keyword overrides, as sorted ``(option, value)``
    pairs; ``path``: the file (None: the Python defaults); ``gains``: the resolved ``policy`` section.
    """

    env: tuple[tuple[Text, Any], ...] = ()
    path: Path | None = None
    gains: PolicyConfig = dataclasses.field(default_factory=PolicyConfig)

    @property
    def env_overrides(self) -> dict[str, Any]:
        """The ``env`` section as a fresh dict of ``SlipHopperEnv`` keywords (the caller may change it)."""
        return dict(self.env)


def check_policies(policies: Sequence[str]) -> None:
    """At least one policy, each a known name (:func:`baselines.registry.known_policies`), none twice."""
    from baselines.registry import known_policies

    require(len(policies) >= 1, "policies must name at least one policy")
    unknown = [p for p in policies if p not in known_policies()]
    require(not unknown, f"policies: unknown policy name(s) {unknown}; known: {', '.join(known_policies())}")
    require(len(set(policies)) == len(policies), f"policies must not repeat, got {list(policies)}")


def check_cell_episodes(seeds: int, first_seed: int, hops: int, settle_hops: int) -> None:
    """``seeds >= 1`` from ``first_seed >= 0``; ``hops`` in [1, :data:`MAX_HOPS_PER_CELL`]; ``settle_hops < hops``."""
    require(seeds >= 1, f"seeds must be >= 1, got {seeds}")
    require(first_seed >= 0, f"first_seed must be >= 0, got {first_seed}")
    require(1 <= hops <= MAX_HOPS_PER_CELL, f"hops must be in [1, {MAX_HOPS_PER_CELL}], got {hops}")
    require(0 <= settle_hops < hops, f"settle_hops must be in [0, hops - 1], got {settle_hops}")


def check_backend(backend: str, ray_address: str | None, workers: int) -> None:
    """``backend`` one of :data:`BACKENDS`, a non-empty ``ray_address`` if any, ``workers >= 1``."""
    require(backend in BACKENDS, f"backend must be one of {', '.join(BACKENDS)}, got {backend!r}")
    require(ray_address is None or ray_address.strip() != "", "ray_address must not be empty")
    require(workers >= 1, f"workers must be >= 1, got {workers}")


def named(where: str | Path, load: Callable[[], T], section: str) -> T:
    """Run ``load``; a ConfigError that does not name ``where`` (a file, or the command line) gets
    ``where: section:`` in front."""
    try:
        return load()
    except ConfigError as exc:
        message = str(exc)
        if str(where) not in message:
            message = f"{where}: {section}: {message}"
        raise ConfigError(message) from exc


def read_env_section(path: Path) -> dict[Any, Any]:
    """The ``env`` section of the YAML at ``path`` as it stands there (none: ``{}``).

    Raises :class:`ConfigError` naming the file if the section is not a mapping; the options themselves
    are the caller's to check (:func:`slip_env.config.load_hopper_config`).
    """
    env = load_yaml(path).get("env") or {}
    if not isinstance(env, Mapping):
        raise ConfigError(f"{path}: env: expected a mapping of SlipHopperEnv options, got {env!r}")
    return dict(env)


def env_pairs(env: Mapping[Any, Any]) -> tuple[tuple[str, Any], ...]:
    """``env`` options as the sorted ``(option, value)`` pairs a :class:`GridFile` holds."""
    return tuple(sorted((str(k), v) for k, v in env.items()))


def with_command_line(
    config: T,
    overrides: Mapping[str, Any],
    grid_section: str,
    sections: Sequence[str],
    check_env: Callable[[dict[str, Any]], object] | None = None,
) -> T:
    """``config`` (a grid job's file) with ``GRID.*``, ``policy.*`` and ``env.*`` command-line overrides.

    ``config`` has the grid section ``grid_section``, ``gains`` (the ``policy`` section) and ``env``
    (sorted pairs). Grid and policy keys are checked as strictly as the file; ``check_env(env)``, when
    given, checks the merged env options before they are kept. Raises :class:`ConfigError` naming the
    command line and the section or key.
    """
    mine, unknown = split_overrides(overrides, sections)
    if unknown:
        raise ConfigError(unknown_keys_message("command line", unknown, sections, what="section"))
    by_section: dict[str, dict[str, Any]] = {}
    for key, value in mine.items():
        section, _, name = str(key).partition(".")
        by_section.setdefault(section, {})[name] = value
    grid = replace_checked(getattr(config, grid_section), by_section.get(grid_section, {}),
                           f"command line: {grid_section}")
    gains = replace_checked(config.gains, by_section.get("policy", {}), "command line: policy")
    env = {**dict(config.env), **by_section.get("env", {})}
    if check_env is not None:
        check_env(env)
    return dataclasses.replace(config, **{grid_section: grid}, gains=gains, env=env_pairs(env))


def load_grid_file(
    file_class: type[T],
    grid_class: type,
    grid_section: str,
    sections: Sequence[str],
    path: str | Path | None,
    overrides: Mapping[str, Any] | None,
    check_env: Callable[[str | Path, dict[Any, Any]], object] | None = None,
) -> T:
    """A grid job's file (``file_class``, a :class:`GridFile` whose ``grid_section`` is a ``grid_class``).

    The Python defaults when ``path`` is None, else the file's ``sections`` (no other), its grid and
    ``policy`` sections and its ``env`` options; then the ``section.key`` command-line ``overrides``
    (:func:`with_command_line`). ``check_env(where, env)``, when given, checks the env options of the
    file (``where`` the path) and of the command line (``where`` ``"command line"``). Raises
    :class:`ConfigError` naming the file (or the command line) and the section or key.
    """
    if path is None:
        config = file_class()
    else:
        path = Path(path)
        check_sections(path, sections)
        grid = named(path, lambda: load_section(grid_class, path, grid_section), grid_section)
        gains = named(path, lambda: load_policy_config(path), "policy")
        env = read_env_section(path)
        if check_env is not None:
            check_env(path, env)
        config = file_class(**{grid_section: grid}, env=env_pairs(env), path=path, gains=gains)
    if overrides:
        config = with_command_line(config, overrides, grid_section, sections,
                                   None if check_env is None else lambda env: check_env("command line", env))
    return config


def with_grid_values(config: T, grid_section: str, **overrides: Any) -> T:
    """``config`` with command-line flag values for keys of its grid section (None: not given), checked.

    Returns ``config`` itself when no value is given; a bad value raises :class:`ConfigError` prefixed
    ``command line:``.
    """
    given = {k: v for k, v in overrides.items() if v is not None}
    if not given:
        return config
    try:
        grid = dataclasses.replace(getattr(config, grid_section), **given)
    except ConfigError as exc:
        raise ConfigError(f"command line: {exc}") from exc
    return dataclasses.replace(config, **{grid_section: grid})
