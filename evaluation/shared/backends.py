"""Where a grid job's cells run (the sweep's, the robustness benchmark's): local processes, or Ray tasks
(a Ray instance started here, or a cluster).

The backends are :mod:`slip_common.task_backends` (one home, shared with multi-seed training); a grid job
uses the pool flavour of the local backend (cells are short and start no processes of their own) and one
CPU a Ray task.
"""

from slip_common.task_backends import Backend, LocalBackend, RayBackend, make_backend

__all__ = ["Backend", "LocalBackend", "RayBackend", "make_backend"]
