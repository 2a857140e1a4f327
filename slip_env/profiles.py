"""Target-speed profiles: what forward speed (m/s) the hopper should run at, hop by hop.

A profile is a small frozen object with ``target_speed(hop) -> float`` (``hop`` = 0-based index of
the hop about to be made) and ``num_hops`` (``None`` = endless; otherwise the episode is truncated
after that many hops). Pass one to ``env.reset(options={"speed_profile": profile})``.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from typing import Protocol, runtime_checkable


@runtime_checkable
class SpeedProfile(Protocol):
    """What the env needs from a profile."""

    num_hops: int | None

    def target_speed(self, hop: int) -> float: ...


def _check_speed(speed: float, what: str) -> float:
    if isinstance(speed, bool) or not isinstance(speed, (int, float)) or not math.isfinite(speed) or speed < 0:
        raise ValueError(f"{what} must be a finite speed >= 0 m/s, got {speed!r}")
    return float(speed)


def _check_hop(hop: int) -> int:
    if isinstance(hop, bool) or not isinstance(hop, int) or hop < 0:
        raise ValueError(f"hop must be an integer >= 0, got {hop!r}")
    return hop


@dataclasses.dataclass(frozen=True)
class ConstantProfile:
    """The same target ``speed`` (m/s) for every hop; ``num_hops`` hops or endless."""

    speed: float
    num_hops: int | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "speed", _check_speed(self.speed, "ConstantProfile speed"))
        if self.num_hops is not None and (isinstance(self.num_hops, bool) or not isinstance(self.num_hops, int)
                                          or self.num_hops < 1):
            raise ValueError(f"ConstantProfile num_hops must be None or an integer >= 1, got {self.num_hops!r}")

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
        if isinstance(self.hops_per_step, bool) or not isinstance(self.hops_per_step, int) or self.hops_per_step < 1:
            raise ValueError(f"MultistepProfile hops_per_step must be an integer >= 1, got {self.hops_per_step!r}")

    @property
    def num_hops(self) -> int:
        return len(self.speeds) * self.hops_per_step

    def target_speed(self, hop: int) -> float:
        return self.speeds[min(_check_hop(hop) // self.hops_per_step, len(self.speeds) - 1)]


def _steps(start: float, stop: float, step: float) -> tuple[float, ...]:
    if not step > 0:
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
    start: float = 1.5, stop: float = 7.5, step: float = 1.0, hops_per_step: int = 15
) -> MultistepProfile:
    """1.5, 2.5, ..., 7.5 m/s, each held 15 hops: for model selection during training, so that the
    paper's profile stays a held-out test."""
    return MultistepProfile(_steps(start, stop, step), hops_per_step)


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
