"""A probe inside a hop: a frame clock (``slip_env.simulation.FrameClock``) that calls back instead of drawing."""

from __future__ import annotations

from collections.abc import Callable


class EveryPeriod:
    """Calls ``callback`` after the first advance that reaches ``start_s``, then every ``period_s`` of simulated
    time (``-inf`` and 0: after every advance)."""

    def __init__(self, start_s: float, period_s: float, callback: Callable[[], None]) -> None:
        self.next_frame_s = start_s
        self.period_s = period_s
        self.callback = callback

    def on_frame(self) -> None:
        self.callback()
        self.next_frame_s += self.period_s
