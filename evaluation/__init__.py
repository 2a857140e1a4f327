"""Evaluation: the jobs that run policies and models and write reports (markdown, JSON, CSV, PNG).

One sub-package per job, :mod:`evaluation.runs` (policy x profile x seed), :mod:`evaluation.study`
(the paper's stiffness study) and :mod:`evaluation.sweep` (robustness maps), independent of each
other; what two of them use lives in :mod:`evaluation.shared`. Flat: ``run_all`` (the main job, which
composes the study and the runs), ``video`` and ``build_table``.
"""
