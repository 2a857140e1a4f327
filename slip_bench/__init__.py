"""The ``slip-bench`` command line: one entry point for studies, evaluation, training and videos."""
