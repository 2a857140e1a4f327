"""Speed profiles: values, lengths, and bad profiles failing by name."""

import pytest

from slip_env.profiles import (
    ConstantProfile,
    MultistepProfile,
    SpeedProfile,
    braking_multistep,
    make_profile,
    paper_multistep,
    ultra_multistep,
)


def test_constant() -> None:
    profile = ConstantProfile(3.0)
    assert profile.target_speed(0) == profile.target_speed(999) == 3.0
    assert profile.num_hops is None
    assert ConstantProfile(2.0, num_hops=5).num_hops == 5
    assert isinstance(profile, SpeedProfile)


def test_multistep() -> None:
    profile = MultistepProfile((1.0, 2.0, 4.0), hops_per_step=3)
    assert [profile.target_speed(h) for h in range(10)] == [1, 1, 1, 2, 2, 2, 4, 4, 4, 4]
    assert profile.num_hops == 9


def test_paper_and_ultra() -> None:
    paper = paper_multistep()
    assert paper.speeds == (1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0)
    assert paper.hops_per_step >= 15
    assert ultra_multistep().speeds == tuple(float(v) for v in range(1, 16))
    braking = make_profile("braking")
    assert braking == braking_multistep()
    assert braking.speeds == tuple(float(v) for v in range(15, 0, -1))
    assert braking.num_hops == 15 * 20


@pytest.mark.parametrize(
    ("make", "fragment"),
    [
        (lambda: ConstantProfile(-1.0), "speed"),
        (lambda: ConstantProfile(float("nan")), "speed"),
        (lambda: ConstantProfile(1.0, num_hops=0), "num_hops"),
        (lambda: MultistepProfile((), 3), "speeds"),
        (lambda: MultistepProfile((1.0, -2.0), 3), r"speeds\[1\]"),
        (lambda: MultistepProfile((1.0,), 0), "hops_per_step"),
        (lambda: paper_multistep(step=0.0), "step"),
        (lambda: paper_multistep(start=5.0, stop=1.0), "stop"),
    ],
)
def test_bad_profiles(make, fragment: str) -> None:
    with pytest.raises(ValueError, match=fragment):
        make()


def test_bad_hop_index() -> None:
    with pytest.raises(ValueError, match="hop"):
        ConstantProfile(1.0).target_speed(-1)
