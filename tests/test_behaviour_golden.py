"""Behaviour regression: a few hops per policy must match the committed reference (see the tolerances below).

The reference ``tests/data/golden_hops.json`` was recorded by ``benchmarks/golden_hops.py`` before the
layering refactor into packages, with the simulator build pinned in ``constraints-cpu.txt``. On that
build the analytic cases reproduce bit for bit; the comparison allows a relative 1e-9 (analytic) and
1e-5 (PPO: torch's float32 kernels differ by an ulp between CPUs), so any change of behaviour still
fails while another CPU's rounding does not. Physics step counts and terminations compare exactly.
"""

from __future__ import annotations

import pytest
from golden_reference import committed_reference, golden_module

REFERENCE = committed_reference("golden_hops.json")
GOLDEN = golden_module()


def test_reference_covers_every_case() -> None:
    assert set(REFERENCE) == {f"{profile}-{policy}" for profile, policy, _ in GOLDEN.CASES}


@pytest.mark.slow
@pytest.mark.parametrize(("profile", "policy", "hops"), GOLDEN.CASES, ids=[f"{p}-{q}" for p, q, _ in GOLDEN.CASES])
def test_hops_match_the_reference(profile: str, policy: str, hops: int) -> None:
    rows = GOLDEN.record(profile, policy, hops)
    expected = REFERENCE[f"{profile}-{policy}"]
    assert len(rows) == len(expected)
    tolerance = 1e-5 if policy == "ppo-residual" else 1e-9
    for hop, (row, want) in enumerate(zip(rows, expected, strict=True)):
        assert len(row) == len(want), f"hop {hop} differs in length"
        for index, (value, reference) in enumerate(zip(row, want, strict=True)):
            if isinstance(reference, float) and not isinstance(value, bool):
                assert value == pytest.approx(reference, rel=tolerance, abs=1e-12, nan_ok=True), (
                    f"hop {hop}, value {index} differs"
                )
            else:
                assert value == reference, f"hop {hop}, value {index} differs"
