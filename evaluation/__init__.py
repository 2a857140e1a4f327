"""Evaluation: per-hop logs -> metrics -> reports (markdown, JSON, CSV, PNG)."""
