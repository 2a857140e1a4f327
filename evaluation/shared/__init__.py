"""What the evaluation jobs share: the episode loop and its log schema, per-episode metrics, the process pool,
cache fingerprints, the hidden work folders and the ``--model`` check.

A module lives here when two jobs use it; it imports no job, so every job stays independent of the others.
"""
