"""What both golden-hop tests load: the recorder (``benchmarks/golden_hops.py``) and a committed reference."""

from __future__ import annotations

import json
from types import ModuleType
from typing import Any

from benchmark_scripts import ROOT, benchmark_module


def golden_module() -> ModuleType:
    """``benchmarks/golden_hops.py`` as a module."""
    return benchmark_module("golden_hops")


def committed_reference(name: str) -> dict[str, Any]:
    """The committed reference ``tests/data/NAME``."""
    return json.loads((ROOT / "tests" / "data" / name).read_text())
