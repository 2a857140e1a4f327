"""A process pool that stops at once: Ctrl-C or the first error terminates every worker, finished work is kept."""

from __future__ import annotations

import multiprocessing
import signal
import threading
from collections.abc import Callable, Sequence
from typing import TypeVar

TaskT = TypeVar("TaskT")
ResultT = TypeVar("ResultT")


def _ignore_sigint() -> None:
    # Workers leave Ctrl-C to the parent, which saves what finished and then terminates them.
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def run_in_pool(
    pending: Sequence[TaskT], execute: Callable[[TaskT], ResultT], finish: Callable[[ResultT], None], workers: int
) -> None:
    """Run ``execute`` on every item of ``pending`` on ``workers`` processes (any picklable tasks).

    ``finish`` runs in this process as each result arrives (a run log, a sweep cell); an exception in
    ``execute`` or ``finish``, or Ctrl-C, terminates every worker at once and propagates.
    """
    done = threading.Event()
    errors: list[BaseException] = []
    remaining = [len(pending)]

    def on_result(result: ResultT) -> None:  # runs in the pool's result thread, as each result arrives
        try:
            finish(result)
        except BaseException as exc:  # a failed save must stop the evaluation, not vanish in a thread
            errors.append(exc)
        remaining[0] -= 1
        if remaining[0] == 0 or errors:
            done.set()

    def on_error(exc: BaseException) -> None:
        errors.append(exc)
        done.set()

    pool = multiprocessing.get_context().Pool(workers, initializer=_ignore_sigint)
    try:
        for task in pending:
            pool.apply_async(execute, (task,), callback=on_result, error_callback=on_error)
        while not done.wait(0.2):  # a timed wait so that Ctrl-C reaches this thread at once
            pass
        if errors:
            raise errors[0]
        pool.close()
    except BaseException:
        pool.terminate()  # SIGTERM to every worker now: no waiting for runs in progress
        raise
    finally:
        pool.join()
