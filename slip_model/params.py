"""The spring-mass runner's parameters and the paper's touchdown strategy, and the parameter vocabulary.

Every configuration of the project is a frozen, validated dataclass built with :func:`parameters`
(pydantic v2 dataclasses): types are checked strictly (a number is never a bool or a string, and must
be finite), ranges by each class's ``__post_init__``, unknown keys are rejected. The defaults in these
classes are the one source of defaults; YAML files only override them. Reading YAML is
:mod:`slip_common.config`'s job, which names the file and dotted key of a bad value.
"""

from __future__ import annotations

import ast
import dataclasses
import functools
import inspect
import itertools
import math
import textwrap
import typing
from collections.abc import Iterable
from typing import Annotated, Any, TypeVar

import numpy as np
from pydantic import BeforeValidator, ConfigDict, Strict, ValidationError
from pydantic.dataclasses import dataclass as _pydantic_dataclass

T = TypeVar("T")


def _python_scalar(value: Any) -> Any:
    """A NumPy scalar as the Python scalar it holds (so ``np.int64(3)`` is an integer, ``np.bool_`` a bool)."""
    return value.item() if isinstance(value, np.generic) else value


#: A finite real number (an int is accepted), never a bool or a string.
Real = Annotated[float, BeforeValidator(_python_scalar), Strict()]
#: An integer, never a bool, a float or a string.
Integer = Annotated[int, BeforeValidator(_python_scalar), Strict()]
#: ``true`` or ``false``, never a number.
Flag = Annotated[bool, BeforeValidator(_python_scalar), Strict()]
#: A string, never a number.
Text = Annotated[str, Strict()]

#: Unknown keys are errors; infinities and NaN are not numbers a parameter may take.
PARAMETERS_CONFIG = ConfigDict(extra="forbid", allow_inf_nan=False)


class ConfigError(ValueError):
    """A configuration file, mapping or value is missing, malformed, or holds a bad key or value."""


def unknown_keys_message(where: str, unknown: Iterable[Any], known: Iterable[str], what: str = "key") -> str:
    """The one wording of an unknown-key error: ``where: unknown key(s) 'a', 'b'; known keys: ...``."""
    unknown = sorted(str(k) for k in unknown)
    return (
        f"{where}: unknown {what}(s) {', '.join(repr(k) for k in unknown)}; "
        f"known {what}s: {', '.join(sorted(known))}"
    )


def _field_names(cls: Any) -> list[str]:
    return [f.name for f in dataclasses.fields(cls) if f.init] if dataclasses.is_dataclass(cls) else []


def _class_at(cls: Any, loc: tuple[Any, ...]) -> Any:
    """The dataclass reached from ``cls`` along the field names of ``loc`` (None past a non-dataclass)."""
    for name in loc:
        if not dataclasses.is_dataclass(cls) or not isinstance(name, str):
            return None
        hint = typing.get_type_hints(cls).get(name)
        cls = hint if dataclasses.is_dataclass(hint) else None
    return cls


def describe_validation_error(exc: ValidationError, cls: Any, where: str, at: tuple[str, ...] = ()) -> str:
    """``exc`` as one message per problem, each naming ``where`` and the dotted key: ``where: env.max_hops: what``.

    ``at`` is the dotted location of ``cls`` itself (for example ``("env",)`` for one section of a file).
    """
    lines = []
    for error in exc.errors():
        loc = tuple(str(part) for part in error["loc"] if part != "__post_init__")
        if error["type"] == "unexpected_keyword_argument" and loc:
            parent = ".".join((*at, *loc[:-1]))
            lines.append(unknown_keys_message(": ".join(part for part in (where, parent) if part), [loc[-1]],
                                              _field_names(_class_at(cls, loc[:-1]))))
            continue
        dotted = ".".join((*at, *loc))
        message = error["msg"].removeprefix("Value error, ")
        if error["type"] not in ("value_error", "assertion_error") and "input" in error:
            message = f"{message}, got {error['input']!r}"
        lines.append(": ".join(part for part in (where, dotted, message) if part))
    return "; ".join(lines)


def parameters(cls: type[T]) -> type[T]:
    """Make ``cls`` a frozen, validated parameter dataclass (pydantic, strict types, unknown keys rejected).

    A bad value raises :class:`ConfigError` naming the field. Why a dataclass rather than
    a ``BaseModel``: the stdlib ``dataclasses`` API (``fields``, ``asdict``, ``replace``, pickling to
    worker processes) keeps working, and ``replace`` re-validates.
    """
    cls = _pydantic_dataclass(frozen=True, config=PARAMETERS_CONFIG)(cls)
    validated_init = cls.__init__

    @functools.wraps(validated_init)
    def init_raising_config_error(self: Any, *args: Any, **kwargs: Any) -> None:
        try:
            validated_init(self, *args, **kwargs)
        except ValidationError as exc:
            raise ConfigError(describe_validation_error(exc, cls, "")) from None

    cls.__init__ = init_raising_config_error
    return cls


def field_docs(cls: type) -> dict[str, str]:
    """The docstring written under each field of the dataclass ``cls`` where it is declared, by field name,
    folded into one line (a field without one is left out): what the env page's Arguments table shows."""
    tree = ast.parse(textwrap.dedent(inspect.getsource(cls)))
    body = next(node for node in tree.body if isinstance(node, ast.ClassDef)).body
    docs = {}
    for node, after in itertools.pairwise(body):
        if (
            isinstance(node, ast.AnnAssign)
            and isinstance(node.target, ast.Name)
            and isinstance(after, ast.Expr)
            and isinstance(after.value, ast.Constant)
            and isinstance(after.value.value, str)
        ):
            docs[node.target.id] = " ".join(inspect.cleandoc(after.value.value).split())
    return docs


def require(condition: bool, message: str) -> None:
    """Raise :class:`ConfigError` with ``message`` unless ``condition`` holds (for ``__post_init__``)."""
    if not condition:
        raise ConfigError(message)


@parameters
class RobotConfig:
    """The spring-mass runner: point mass on a massless spring leg (the paper's Table 1)."""

    mass_kg: Real = 30.0
    """The point mass (kg)."""
    leg_rest_length_m: Real = 0.6
    """The massless leg's rest length (m)."""
    gravity_m_per_s2: Real = 9.81
    """Gravity's magnitude (m/s^2)."""

    def __post_init__(self) -> None:
        require(self.mass_kg > 0, f"mass_kg must be > 0, got {self.mass_kg}")
        require(self.leg_rest_length_m > 0, f"leg_rest_length_m must be > 0, got {self.leg_rest_length_m}")
        require(self.gravity_m_per_s2 > 0, f"gravity_m_per_s2 must be > 0, got {self.gravity_m_per_s2}")


@parameters
class StrategyConfig:
    """The paper's Figure 2 touchdown plan.

    ``theta_max`` (the largest touchdown angle allowed) is piecewise linear in the desired speed
    through the points (``theta_max_speeds_m_per_s``, ``theta_max_deg``), held flat outside them:
    15 deg at low speed rising to 30 deg by 3 m/s in the paper.
    """

    stance_time_specified_s: Real = 0.2
    """``Ts_specify``: the stance time the plan asks for while the angle it needs stays under ``theta_max`` (s)."""
    stance_time_min_s: Real = 0.07
    """The shortest stance time the plan should need (s): above the floor speed an angle-limited plan needs less."""
    theta_max_speeds_m_per_s: tuple[Real, ...] = (1.0, 3.0)
    """The desired speeds (m/s) of the points of ``theta_max`` ..."""
    theta_max_deg: tuple[Real, ...] = (15.0, 30.0)
    """... and its values there (deg): the largest touchdown angle allowed."""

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
