"""The SLIP model as pure functions: touchdown geometry, exact stance, stiffness closed forms and strategy.

Imports nothing of the project and no simulator (gymnasium, mujoco, torch): everything above it
(the env, the policies, the study) builds on these functions.
"""
