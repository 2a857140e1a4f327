"""Names that moved or were renamed keep working for one minor version, with a ``DeprecationWarning``.

A module whose public names moved ends with ``__getattr__ = moved_names(__name__, {...})`` (PEP 562): an
old name is then looked up in its new module when first asked for, with a warning that names the new place
and the version that drops the old one. The new module is imported by name (``importlib``), only when an
old name is used: the old module need not import the new one, so no circle of imports is made.
"""

from __future__ import annotations

import importlib
import warnings
from collections.abc import Callable, Mapping
from typing import Any

#: The version that drops the names deprecated in this one (one minor version later; CHANGELOG.md, Deprecated).
REMOVED_IN = "0.7.0"


def moved_names(
    module_name: str,
    moves: Mapping[str, str],
    retired: Mapping[str, tuple[Any, str]] | None = None,
    removed_in: str = REMOVED_IN,
) -> Callable[[str], Any]:
    """A module ``__getattr__`` for the names of ``module_name`` that moved: ``moves[old]`` is
    ``"package.module:new_name"`` (or ``"package.module"`` where the name is the same there); ``retired[old]``
    is ``(value, why)`` for a name that nothing reads any more, which keeps its last value meanwhile.

    Raises:
        AttributeError: for any other name, as a module without the name would.
    """
    retired = retired or {}

    def __getattr__(name: str) -> Any:  # noqa: N807 (a module __getattr__, PEP 562)
        if name in retired:
            value, why = retired[name]
            warnings.warn(f"{module_name}.{name} is deprecated: {why} (the name goes in {removed_in})",
                          DeprecationWarning, stacklevel=2)
            return value
        if name not in moves:
            raise AttributeError(f"module {module_name!r} has no attribute {name!r}")
        new_module, _, new_name = moves[name].partition(":")
        new_name = new_name or name
        warnings.warn(
            f"{module_name}.{name} is deprecated: use {new_module}.{new_name} (the old name goes in {removed_in})",
            DeprecationWarning,
            stacklevel=2,
        )
        return getattr(importlib.import_module(new_module), new_name)

    return __getattr__
