"""The process pool every evaluation job runs its runs and cells on (its one home: :mod:`slip_common.process_pool`)."""

from slip_common.process_pool import run_in_pool

__all__ = ["run_in_pool"]
