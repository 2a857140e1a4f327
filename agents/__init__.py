"""Learned policies: the PPO residual on top of TMM."""
