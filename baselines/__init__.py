"""The analytic baseline policies of ``SlipHopper-v0`` and the one policy registry.

:mod:`baselines.protocol` defines what a policy is, :mod:`baselines.policies` the analytic ones
(closed forms TMM / TMM-implicit / HMM, the numerical and tabulated exact stiffness, Raibert),
:mod:`baselines.registry` builds any of them, and the learned ``ppo-residual``, by name.
"""
