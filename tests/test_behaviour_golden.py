"""Behaviour regression: a few hops per policy must match the committed reference bit for bit.

The reference ``tests/data/golden_hops.json`` was recorded by ``benchmarks/golden_hops.py`` before the
layering refactor (issue 11); a refactor that changes any action, observation, reward or physics
step count by one ulp fails here.
"""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
REFERENCE = json.loads((ROOT / "tests" / "data" / "golden_hops.json").read_text())


def _golden_module():
    spec = importlib.util.spec_from_file_location("golden_hops", ROOT / "benchmarks" / "golden_hops.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


GOLDEN = _golden_module()


def test_reference_covers_every_case() -> None:
    assert set(REFERENCE) == {f"{profile}-{policy}" for profile, policy, _ in GOLDEN.CASES}


@pytest.mark.slow
@pytest.mark.parametrize(("profile", "policy", "hops"), GOLDEN.CASES, ids=[f"{p}-{q}" for p, q, _ in GOLDEN.CASES])
def test_hops_are_bitwise_identical(profile: str, policy: str, hops: int) -> None:
    rows = GOLDEN.record(profile, policy, hops)
    expected = REFERENCE[f"{profile}-{policy}"]
    assert len(rows) == len(expected)
    for hop, (row, want) in enumerate(zip(rows, expected, strict=True)):
        assert row == want, f"hop {hop} differs"
