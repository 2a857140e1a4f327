"""Process pools that stop at once: Ctrl-C or the first error terminates every worker, finished work is kept.

:func:`run_in_pool` for many short tasks (runs, sweep cells), :func:`run_in_processes` for a few long ones
that start processes of their own (training runs).
"""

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


def _run_one(execute: Callable, task: object, results: object) -> None:
    _ignore_sigint()
    try:
        results.put((True, execute(task)))
    except BaseException as exc:  # the parent re-raises it; a worker never swallows an error
        results.put((False, exc))


def run_in_processes(
    pending: Sequence[TaskT], execute: Callable[[TaskT], ResultT], finish: Callable[[ResultT], None], workers: int
) -> None:
    """Like :func:`run_in_pool`, but one fresh non-daemonic process a task, at most ``workers`` at a time.

    Why not a pool: pool workers are daemonic and may not start processes of their own, and a training
    task starts its vectorised envs' workers. A task process that dies without a result (killed, a
    crash) raises ``RuntimeError`` naming its exit code; any error or Ctrl-C terminates the others.
    """
    context = multiprocessing.get_context("spawn")
    running: dict[int, tuple[multiprocessing.process.BaseProcess, object]] = {}
    tasks = list(enumerate(pending))
    try:
        while tasks or running:
            while tasks and len(running) < workers:
                index, task = tasks.pop(0)
                results = context.SimpleQueue()
                process = context.Process(target=_run_one, args=(execute, task, results))
                process.start()
                running[index] = (process, results)
            for index, (process, results) in list(running.items()):
                exited = not process.is_alive()
                if results.empty():
                    if not exited:
                        continue
                    process.join()
                    del running[index]
                    raise RuntimeError(f"task {index} died without a result (exit code {process.exitcode})")
                ok, value = results.get()
                process.join()
                del running[index]
                if not ok:
                    raise value
                finish(value)
            threading.Event().wait(0.2)  # a timed wait so that Ctrl-C reaches this thread at once
    finally:
        for process, _ in running.values():
            process.terminate()
            process.join()
