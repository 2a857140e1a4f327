"""What an env checker said, and which of its messages an env documents as deliberate (shared by the
env and residual-env checker tests)."""

from __future__ import annotations

import warnings
from collections.abc import Callable, Sequence


def checker_messages(check: Callable[[], object]) -> list[str]:
    """The warning messages ``check()`` emits, each one (no filter swallows a repeat)."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check()
    return [str(w.message) for w in caught]


def deliberate_fragments(messages: Sequence[str], deliberate: Sequence[str]) -> list[str]:
    """The deliberate fragment each message contains, in order; a message with none fails by name."""
    found = []
    for message in messages:
        matches = [fragment for fragment in deliberate if fragment in message]
        assert matches, f"undocumented checker warning: {message}"
        found.extend(matches)
    return found
