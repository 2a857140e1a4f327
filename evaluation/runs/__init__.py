"""The policy x profile x seed runs (``slip-bench evaluate``): specs, the run cache, the runner, the report and plots.

A job of its own: it imports :mod:`evaluation.shared` and never another job (the import-linter
contracts in ``pyproject.toml``).
"""
