"""Helpers every layer above the SLIP model shares: the strict YAML config loader (with the
``section.key=value`` overrides) and whole-or-nothing output writes. Imports only :mod:`slip_model.params`
(the parameter vocabulary) of the project."""
