"""The robustness benchmark (``slip-bench robustness``): every policy under uneven ground, pushes, sensing
noise and an inexact spring, each disturbance's magnitude swept; config, cells, statistics, report.

A job of its own: it imports :mod:`evaluation.shared` (the episode loop, the cell outcome, the backends,
the journal and the cell loop) and never another job.
"""
