"""Target-speed profiles: what forward speed (m/s) the hopper should run at, hop by hop.

A profile is a small frozen object with ``target_speed(hop) -> float`` (``hop`` = 0-based index of
the hop about to be made) and ``num_hops`` (``None`` = endless; otherwise the episode is truncated
after that many hops). Pass one to ``env.reset(options={"speed_profile": profile})``.

Every target is a finite real number of m/s in [0, :data:`~slip_env.validation.MAX_SPEED_M_PER_S`]; Python and NumPy
reals are accepted alike, bools, strings and complex numbers never. The env wraps a profile of its
own making in :class:`CheckedProfile`, which checks each value as it is asked for.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from typing import Any, Protocol, runtime_checkable

from slip_env.validation import MAX_SPEED_M_PER_S, InvalidInputError, integer, is_real
from slip_env.validation import speed as _speed

__all__ = ["MAX_SPEED_M_PER_S", "CheckedProfile", "ConstantProfile", "MultistepProfile", "SpeedProfile"]


@runtime_checkable
class SpeedProfile(Protocol):
    """What the env needs from a profile."""

    num_hops: int | None

    def target_speed(self, hop: int) -> float: ...


def _check_speed(speed: Any, what: str) -> float:
    return _speed(speed, what)


def _check_hop(hop: int) -> int:
    return integer(hop, "hop", 0)


def _check_num_hops(num_hops: Any, what: str) -> int | None:
    return None if num_hops is None else integer(num_hops, what, 1)


@dataclasses.dataclass(frozen=True)
class ConstantProfile:
    """The same target ``speed`` (m/s) for every hop; ``num_hops`` hops or endless."""

    speed: float
    num_hops: int | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "speed", _check_speed(self.speed, "ConstantProfile speed"))
        object.__setattr__(self, "num_hops", _check_num_hops(self.num_hops, "ConstantProfile num_hops"))

    def target_speed(self, hop: int) -> float:
        _check_hop(hop)
        return self.speed


@dataclasses.dataclass(frozen=True)
class MultistepProfile:
    """The paper's multistep acceleration: ``speeds[i]`` (m/s) held for ``hops_per_step`` hops each.

    ``num_hops = len(speeds) * hops_per_step``; past the end the last speed is returned.
    """

    speeds: tuple[float, ...]
    hops_per_step: int

    def __post_init__(self) -> None:
        if isinstance(self.speeds, (str, bytes)) or not isinstance(self.speeds, Sequence) or len(self.speeds) == 0:
            raise ValueError(f"MultistepProfile speeds must be a non-empty sequence of speeds, got {self.speeds!r}")
        speeds = tuple(_check_speed(s, f"MultistepProfile speeds[{i}]") for i, s in enumerate(self.speeds))
        object.__setattr__(self, "speeds", speeds)
        object.__setattr__(self, "hops_per_step", integer(self.hops_per_step, "MultistepProfile hops_per_step", 1))

    @property
    def num_hops(self) -> int:
        return len(self.speeds) * self.hops_per_step

    def target_speed(self, hop: int) -> float:
        return self.speeds[min(_check_hop(hop) // self.hops_per_step, len(self.speeds) - 1)]


class CheckedProfile:
    """A user's profile with every value checked as the env asks for it.

    ``num_hops`` is checked once (None or an integer >= 1), each ``target_speed(hop)`` on every call;
    a bad value raises :class:`slip_env.validation.InvalidInputError` naming the hop. Why: a custom
    profile returning NaN, a string or 1e300 must fail by name, not become a non-finite observation.
    """

    def __init__(self, profile: SpeedProfile) -> None:
        self.profile = profile
        self.num_hops = _check_num_hops(getattr(profile, "num_hops", None), "speed_profile.num_hops")

    def target_speed(self, hop: int) -> float:
        return _check_speed(self.profile.target_speed(hop), f"speed_profile.target_speed({hop})")

    def __repr__(self) -> str:
        return f"CheckedProfile({self.profile!r})"


def checked_profile(profile: Any) -> SpeedProfile:
    """``profile`` ready for the env: the built-in profiles as they are (checked when built), others wrapped."""
    if isinstance(profile, (ConstantProfile, MultistepProfile, CheckedProfile)):
        return profile
    if not (callable(getattr(profile, "target_speed", None)) and hasattr(profile, "num_hops")):
        raise InvalidInputError(
            "speed_profile", f"must have target_speed(hop) and num_hops (a SpeedProfile), got {profile!r}"
        )
    return CheckedProfile(profile)


def _steps(start: float, stop: float, step: float) -> tuple[float, ...]:
    if not (is_real(step) and step > 0):
        raise ValueError(f"step must be > 0 m/s, got {step!r}")
    if stop < start:
        raise ValueError(f"stop ({stop}) must be >= start ({start})")
    count = int(math.floor((stop - start) / step + 1e-9)) + 1
    return tuple(round(start + i * step, 12) for i in range(count))


def paper_multistep(
    start: float = 1.0, stop: float = 8.0, step: float = 1.0, hops_per_step: int = 20
) -> MultistepProfile:
    """The paper's co-simulation profile: 1, 2, ..., 8 m/s, each held ``hops_per_step`` hops."""
    return MultistepProfile(_steps(start, stop, step), hops_per_step)


def ultra_multistep(
    start: float = 1.0, stop: float = 15.0, step: float = 1.0, hops_per_step: int = 20
) -> MultistepProfile:
    """The ultra-high-speed extension: 1 .. 15 m/s in 1 m/s steps, each held ``hops_per_step`` hops."""
    return MultistepProfile(_steps(start, stop, step), hops_per_step)


def braking_multistep(
    start: float = 15.0, stop: float = 1.0, step: float = 1.0, hops_per_step: int = 20
) -> MultistepProfile:
    """Braking from top speed: 15, 14, .., 1 m/s, each held ``hops_per_step`` hops (the ultra profile reversed)."""
    return MultistepProfile(tuple(reversed(_steps(stop, start, step))), hops_per_step)


def low_multistep(
    start: float = 1.0, stop: float = 2.0, step: float = 0.5, hops_per_step: int = 8
) -> MultistepProfile:
    """A short low-speed check: 1, 1.5, 2 m/s, each held 8 hops (quick runs and tests)."""
    return MultistepProfile(_steps(start, stop, step), hops_per_step)


def validation_multistep(
    start: float = 1.5, stop: float = 13.5, step: float = 2.0, hops_per_step: int = 10
) -> MultistepProfile:
    """1.5, 3.5, ..., 13.5 m/s and back down to 1.5, each held 10 hops: model selection during
    training over the whole speed range, accelerating and braking, at speeds none of the test
    profiles (paper, ultra, braking: whole m/s) holds."""
    up = _steps(start, stop, step)
    return MultistepProfile(up + tuple(reversed(up[:-1])), hops_per_step)


#: Named profiles, for command lines and configs.
PROFILES = {
    "paper": paper_multistep,
    "ultra": ultra_multistep,
    "braking": braking_multistep,
    "low": low_multistep,
    "validation": validation_multistep,
}


def make_profile(name: str) -> MultistepProfile:
    """The profile called ``name`` (one of :data:`PROFILES`) with its default settings."""
    if name not in PROFILES:
        raise ValueError(f"unknown speed profile {name!r}; known: {', '.join(PROFILES)}")
    return PROFILES[name]()
