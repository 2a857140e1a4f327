"""What the config tests share: a YAML file its loader must refuse, with a message naming what is wrong."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path

import pytest

from slip_common.config import ConfigError


def assert_refused(load: Callable[[Path], object], path: Path, cases: Sequence[tuple[str, str]]) -> None:
    """For each ``(text, match)``: ``path`` holding ``text``, ``load(path)`` raises a ConfigError matching ``match``."""
    for text, match in cases:
        path.write_text(text)
        with pytest.raises(ConfigError, match=match):
            load(path)
