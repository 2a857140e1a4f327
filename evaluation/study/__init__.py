"""The paper's numerical stiffness study (``slip-bench stiffness``, its Figures 5 and 6): config, points, plots, report.

A job of its own: it runs the stance models directly (no env) and imports no other job.
"""
