"""What the evaluation jobs share: the episode loop and its log schema, per-episode metrics, the process pool,
cache fingerprints, the hidden work folders, the ``--model`` check, and what every grid job (the sweep, the
robustness benchmark) shares: its command line, its config rules, its journal, cell loop and steps.

A module lives here when two jobs use it; it imports no job, so every job stays independent of the others.
"""
