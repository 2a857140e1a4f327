"""The learners' algorithms: which stable-baselines3 class a config trains, built from its sections."""

from __future__ import annotations

from typing import Any

from agents.config import ResidualTrainingConfig


def algorithm_class(algorithm: str) -> Any:
    """``stable_baselines3.PPO`` or ``SAC`` for ``learner.algorithm`` (ValueError for another name)."""
    from stable_baselines3 import PPO, SAC

    classes = {"ppo": PPO, "sac": SAC}
    if algorithm not in classes:
        raise ValueError(f"unknown algorithm {algorithm!r}; known: {', '.join(classes)}")
    return classes[algorithm]


def new_model(config: ResidualTrainingConfig, vec_env: Any, tensorboard_log: str, verbose: int = 0) -> Any:
    """A fresh model of ``config``'s learner on ``vec_env``, seeded with ``ppo.seed``, on the CPU."""
    if config.learner.algorithm == "sac":
        keywords = {**config.sac.sac_keywords(), "seed": config.ppo.seed}
    else:
        keywords = config.ppo.ppo_keywords()
    return algorithm_class(config.learner.algorithm)(
        "MlpPolicy", vec_env, **keywords, tensorboard_log=tensorboard_log, device="cpu", verbose=verbose,
    )
