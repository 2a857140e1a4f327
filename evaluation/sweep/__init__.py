"""The robustness sweeps (``slip-bench sweep``): grid and config, cells, rows and journal, backends, report.

A job of its own: it imports :mod:`evaluation.shared` (the episode loop, the metrics, the pool) and
never another job.
"""
