"""Stance models of the spring-mass runner and the analytic policies built on them."""
