"""Where independent tasks run: local processes, or Ray tasks (a Ray instance started here, or a cluster).

A backend runs ``execute(task)`` for every task and calls ``finish(result)`` in this process as each
result arrives, in completion order; the caller saves it at once. Tasks are independent and each is
deterministic from its own inputs, so the backends give the same results for the same tasks (only the
wall times differ). On an error or Ctrl-C every task in progress is stopped at once and the exception
propagates; the results already passed to ``finish`` are the caller's to keep.

Shared by the sweep (``evaluation.sweep``, many short cells) and multi-seed training
(:mod:`agents.multi_seed`, a few long runs that start processes of their own); why here: the agents
layer sits below evaluation and may not import it.
"""

from __future__ import annotations

import logging
from collections.abc import Callable, Sequence
from typing import Any, Protocol, TypeVar

from slip_common.process_pool import run_in_pool, run_in_processes

TaskT = TypeVar("TaskT")
ResultT = TypeVar("ResultT")


class Backend(Protocol):
    """What a job needs from a backend."""

    def describe(self) -> str:
        """One line for reports: which backend, how many workers or CPUs."""
        ...

    def run(
        self, tasks: Sequence[TaskT], execute: Callable[[TaskT], ResultT], finish: Callable[[ResultT], None]
    ) -> None:
        """Run ``execute`` on every task; ``finish`` each result in this process as it arrives."""
        ...


class LocalBackend:
    """``workers`` processes on this machine; 1 = in this process.

    ``isolated=False``: a pool (``slip_common.process_pool.run_in_pool``), for short tasks.
    ``isolated=True``: one fresh non-daemonic process a task (``slip_common.process_pool.run_in_processes``),
    for tasks that start processes of their own.
    """

    def __init__(self, workers: int, isolated: bool = False) -> None:
        self.workers = workers
        self.isolated = isolated

    def describe(self) -> str:
        return f"local ({self.workers} process{'es' if self.workers > 1 else ''})"

    def run(
        self, tasks: Sequence[TaskT], execute: Callable[[TaskT], ResultT], finish: Callable[[ResultT], None]
    ) -> None:
        if self.workers == 1 or len(tasks) <= 1:
            for task in tasks:
                finish(execute(task))
        elif self.isolated:
            run_in_processes(tasks, execute, finish, min(self.workers, len(tasks)))
        else:
            run_in_pool(tasks, execute, finish, min(self.workers, len(tasks)))


class RayBackend:
    """One Ray task (``cpus_per_task`` CPUs) per task.

    With ``address`` None a private local Ray instance of ``num_cpus`` CPUs is started
    (``ray.init(address="local", num_cpus=...)``) and shut down at the end; with an address (``auto``,
    ``HOST:6379``, ``ray://HOST:10001``) the driver joins that cluster and only disconnects at the end.
    If Ray is already initialised in this process (a caller's own ``ray.init``), that instance is used
    as it is and left running. At most ``in_flight_per_cpu`` tasks per cluster CPU are submitted at a
    time, so a job of any size holds a bounded number of task objects. A task whose worker process dies
    (killed, a lost node) is run again by Ray up to ``max_retries`` times; a task that raises is not.
    """

    def __init__(self, address: str | None = None, num_cpus: int = 2, in_flight_per_cpu: int = 2,
                 cpus_per_task: int = 1, max_retries: int = 3) -> None:
        self.address = address
        self.num_cpus = num_cpus
        self.in_flight_per_cpu = in_flight_per_cpu
        self.cpus_per_task = cpus_per_task
        self.max_retries = max_retries
        self._description = "ray"

    def describe(self) -> str:
        return self._description

    def _connect(self) -> bool:
        """Initialise Ray if needed; True if this call did (so :meth:`run` must shut it down)."""
        import ray

        if ray.is_initialized():
            return False
        if self.address is None:
            ray.init(address="local", num_cpus=self.num_cpus, include_dashboard=False,
                     logging_level=logging.WARNING, log_to_driver=False)
        else:
            try:
                ray.init(address=self.address, logging_level=logging.WARNING, log_to_driver=False)
            except (ConnectionError, ValueError) as exc:
                raise ConnectionError(f"--ray-address {self.address}: cannot connect to a Ray cluster ({exc})") from exc
        return True

    def run(
        self, tasks: Sequence[TaskT], execute: Callable[[TaskT], ResultT], finish: Callable[[ResultT], None]
    ) -> None:
        import ray

        started = self._connect()
        try:
            cpus = int(ray.cluster_resources().get("CPU", 1))
            where = "local instance" if self.address is None and started else f"cluster {self.address or 'in use'}"
            self._description = f"ray ({where}, {cpus} CPUs)"
            remote = ray.remote(num_cpus=min(self.cpus_per_task, cpus), max_retries=self.max_retries)(execute)
            window = max(1, cpus * self.in_flight_per_cpu // max(self.cpus_per_task, 1))
            _run_bounded(remote, list(tasks), finish, window)
        finally:
            if started:
                ray.shutdown()


def _run_bounded(remote: Any, tasks: list, finish: Callable[[Any], None], window: int) -> None:
    """Keep at most ``window`` tasks submitted; finish each result as it completes (``ray.wait``)."""
    import ray

    queue = iter(tasks)
    in_flight: list = []
    try:
        while True:
            while len(in_flight) < window:
                task = next(queue, None)
                if task is None:
                    break
                in_flight.append(remote.remote(task))
            if not in_flight:
                return
            # A timed wait so that Ctrl-C reaches this thread at once.
            ready, in_flight = ray.wait(in_flight, num_returns=1, timeout=0.5)
            for ref in ready:
                finish(ray.get(ref))
    except BaseException:
        for ref in in_flight:
            ray.cancel(ref, force=True)  # stop the tasks in progress now, as the local pool does
        raise


def make_backend(name: str, *, workers: int, ray_address: str | None = None, isolated: bool = False,
                 cpus_per_task: int = 1) -> Backend:
    """The backend called ``name`` (``local`` or ``ray``); ``workers`` processes or local Ray CPUs.

    ``isolated`` and ``cpus_per_task``: see :class:`LocalBackend` and :class:`RayBackend`.
    """
    if name == "local":
        if ray_address is not None:
            raise ValueError("a Ray address (--ray-address or ray_address) needs --backend ray; the local backend "
                             "runs on this machine only")
        return LocalBackend(workers, isolated=isolated)
    if name == "ray":
        try:
            import ray  # noqa: F401
        except ImportError as exc:
            raise ValueError(
                "--backend ray needs Ray: pip install -c constraints-cpu.txt -e '.[ray]'"
            ) from exc
        return RayBackend(ray_address, num_cpus=workers, cpus_per_task=cpus_per_task)
    raise ValueError(f"unknown backend {name!r}; known: local, ray")
