"""PPO on ``SlipHopperResidual-v0`` in one file, the CleanRL way, for Gymnasium 1.x vector envs.

Run: ``MUJOCO_GL=egl python examples/cleanrl_ppo_residual.py --total-timesteps 2048 --seed 1``. It prints
``global_step=<hops>, episodic_return=<sum of rewards>, episodic_length=<hops>`` for every finished episode
and one throughput line per update; everything runs on the CPU.

Why it exists: CleanRL's ``ppo_continuous_action.py`` was written for Gymnasium 0.29. On 1.x its
vector env reports finished episodes as ``infos["episode"]`` with an ``infos["_episode"]`` mask, not in
``infos["final_info"]`` (the script prints no return), and resets a finished sub-env on the *next* step
(the script stores that reset step as a transition). This file does both the 1.x way:

- the episode statistics come from ``gymnasium.wrappers.vector.RecordEpisodeStatistics`` and are read
  from ``infos["episode"]`` where ``infos["_episode"]`` is True (:func:`finished_episodes`);
- the step after a sub-env's episode ended only resets it (its action is ignored, no hop is made): that
  step is masked out of the advantages and the loss, and is not counted as a hop (:func:`advantages`).
  The step that ended the episode bootstraps from the value of its final observation if it was a
  truncation (``max_hops`` reached) and from zero if it was a termination (a fall).

One step is one hop (apex to apex), so ``--total-timesteps`` is a number of hops. The defaults are
``configs/ppo_residual.yaml``'s PPO settings; ``slip-bench train`` is the project's trainer (SB3), this is
a readable reference for users of CleanRL. Our code, written after CleanRL's single-file layout.
"""

from __future__ import annotations

import argparse
import dataclasses
import time
from collections.abc import Mapping, Sequence
from typing import Any

import gymnasium as gym
import numpy as np
import torch
from torch import nn
from torch.distributions.normal import Normal

import slip_env

ENV_ID = slip_env.RESIDUAL_ENV_ID


@dataclasses.dataclass(frozen=True)
class Args:
    """The run's settings; the defaults follow ``configs/ppo_residual.yaml`` (``ppo`` section)."""

    total_timesteps: int = 2048  # hops, summed over the envs
    seed: int = 1
    num_envs: int = 2
    num_steps: int = 256  # vector steps per rollout
    max_hops: int = 90  # hops per episode before truncation (RL Baselines3 Zoo's setting for this env)
    learning_rate: float = 1e-3
    anneal_lr: bool = True
    gamma: float = 0.9
    gae_lambda: float = 0.9
    num_minibatches: int = 4
    update_epochs: int = 10
    clip_coef: float = 0.2
    ent_coef: float = 0.0
    vf_coef: float = 0.5
    max_grad_norm: float = 0.5
    log_std_init: float = -1.0  # the Gaussian's initial log std; std e^-1 ~ 0.37 of the residual's range

    def __post_init__(self) -> None:
        positive = ("total_timesteps", "num_envs", "num_steps", "max_hops", "num_minibatches", "update_epochs")
        for name in positive:
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise ValueError(f"--{name.replace('_', '-')} must be an integer >= 1, got {value!r}")
        for name in ("gamma", "gae_lambda"):
            if not 0.0 <= getattr(self, name) <= 1.0:
                raise ValueError(f"--{name.replace('_', '-')} must be in [0, 1], got {getattr(self, name)!r}")
        for name in ("learning_rate", "clip_coef", "max_grad_norm"):
            if not getattr(self, name) > 0.0:
                raise ValueError(f"--{name.replace('_', '-')} must be > 0, got {getattr(self, name)!r}")


def parse_args(argv: Sequence[str] | None = None) -> Args:
    """The command line -> :class:`Args` (one ``--kebab-case`` flag per field); a bad value exits with the
    field's ``ValueError`` message."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    for field in dataclasses.fields(Args):
        flag = f"--{field.name.replace('_', '-')}"
        if field.type == "bool":  # annotations are strings here (from __future__ import annotations)
            parser.add_argument(flag, action=argparse.BooleanOptionalAction, default=field.default)
        else:
            parser.add_argument(flag, type={"int": int, "float": float}[field.type], default=field.default)
    namespace = parser.parse_args(argv)
    try:
        return Args(**vars(namespace))
    except ValueError as error:
        parser.error(str(error))


def make_envs(num_envs: int, max_hops: int, **env_kwargs: Any) -> gym.vector.VectorEnv:
    """``num_envs`` copies of ``SlipHopperResidual-v0`` in one process, with episode statistics and clipped actions.

    The stack: ``gym.make_vec`` (a ``SyncVectorEnv``, next-step autoreset, Gymnasium 1.x's default, named
    here because :func:`advantages` relies on it) -> ``RecordEpisodeStatistics`` (vector version: the return
    and hop count of each finished episode in ``infos["episode"]`` / ``infos["_episode"]``) -> ``ClipAction``
    (the Gaussian's samples leave [-1, 1]; the loss uses the unclipped sample, as CleanRL's does). No
    observation or reward normalisation: the residual env already divides its observation by fixed scales,
    and its rewards are of order one per hop.
    """
    envs = gym.make_vec(
        ENV_ID,
        num_envs=num_envs,
        vectorization_mode="sync",
        vector_kwargs={"autoreset_mode": gym.vector.AutoresetMode.NEXT_STEP},
        max_hops=max_hops,
        **env_kwargs,
    )
    envs = gym.wrappers.vector.RecordEpisodeStatistics(envs)
    return gym.wrappers.vector.ClipAction(envs)


def finished_episodes(infos: Mapping[str, Any]) -> list[tuple[int, float, int]]:
    """``(sub-env index, return, length in hops)`` of each episode that ended in this step, read from
    ``infos["episode"]`` where the ``infos["_episode"]`` mask is True (empty if none ended)."""
    if "_episode" not in infos:
        return []
    ended = np.flatnonzero(infos["_episode"])
    return [(int(i), float(infos["episode"]["r"][i]), int(infos["episode"]["l"][i])) for i in ended]


def layer_init(layer: nn.Linear, std: float = float(np.sqrt(2)), bias_const: float = 0.0) -> nn.Linear:
    """Orthogonal weights of gain ``std`` and constant bias (CleanRL's and SB3's PPO initialisation)."""
    nn.init.orthogonal_(layer.weight, std)
    nn.init.constant_(layer.bias, bias_const)
    return layer


class Agent(nn.Module):
    """A tanh MLP critic and a Gaussian actor with a state-independent log std (64 x 64, SB3's default)."""

    def __init__(self, observation_size: int, action_size: int, log_std_init: float) -> None:
        super().__init__()
        self.critic = nn.Sequential(
            layer_init(nn.Linear(observation_size, 64)),
            nn.Tanh(),
            layer_init(nn.Linear(64, 64)),
            nn.Tanh(),
            layer_init(nn.Linear(64, 1), std=1.0),
        )
        self.actor_mean = nn.Sequential(
            layer_init(nn.Linear(observation_size, 64)),
            nn.Tanh(),
            layer_init(nn.Linear(64, 64)),
            nn.Tanh(),
            # A small last layer starts the policy at a zero residual, i.e. at TMM.
            layer_init(nn.Linear(64, action_size), std=0.01),
        )
        self.actor_logstd = nn.Parameter(torch.full((1, action_size), log_std_init))

    def get_value(self, obs: torch.Tensor) -> torch.Tensor:
        return self.critic(obs)

    def get_action_and_value(
        self, obs: torch.Tensor, action: torch.Tensor | None = None
    ) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor, torch.Tensor]:
        """``(action, log-prob, entropy, value)``; samples the action unless one is given."""
        mean = self.actor_mean(obs)
        distribution = Normal(mean, self.actor_logstd.expand_as(mean).exp())
        if action is None:
            action = distribution.sample()
        return action, distribution.log_prob(action).sum(1), distribution.entropy().sum(1), self.critic(obs)


def advantages(
    rewards: np.ndarray,
    values: np.ndarray,
    next_value: np.ndarray,
    terminations: np.ndarray,
    dones: np.ndarray,
    valid: np.ndarray,
    gamma: float,
    gae_lambda: float,
) -> np.ndarray:
    """GAE(lambda) advantages of a next-step-autoreset rollout, all arrays ``(steps, envs)``.

    ``values[t]`` is the value of the observation before step ``t``; ``next_value`` that of the observation
    after the last step. ``dones[t]`` (termination or truncation) cuts the sum after step ``t``;
    ``terminations[t]`` also zeroes its bootstrap, while a truncated step bootstraps from ``values[t + 1]``,
    which under next-step autoreset is the value of the episode's final observation. ``valid[t]`` is False
    for the step after a done one, which only reset the sub-env: its advantage is 0 and it must be left out
    of the loss.
    """
    steps = rewards.shape[0]
    result = np.zeros_like(rewards)
    running = np.zeros_like(next_value)
    for t in reversed(range(steps)):
        following = next_value if t == steps - 1 else values[t + 1]
        delta = rewards[t] + gamma * following * (1.0 - terminations[t]) - values[t]
        running = (delta + gamma * gae_lambda * (1.0 - dones[t]) * running) * valid[t]
        result[t] = running
    return result


def train(args: Args) -> Agent:
    """Train PPO for ``args.total_timesteps`` hops (to within ``num_envs - 1``), printing every finished
    episode's return; returns the trained agent."""
    rng = np.random.default_rng(args.seed)
    torch.manual_seed(args.seed)
    # A 64-unit MLP gains nothing from more threads, and the envs need the cores.
    torch.set_num_threads(1)

    envs = make_envs(args.num_envs, args.max_hops)
    observation_size = int(np.prod(envs.single_observation_space.shape))
    action_size = int(np.prod(envs.single_action_space.shape))
    agent = Agent(observation_size, action_size, args.log_std_init)
    optimizer = torch.optim.Adam(agent.parameters(), lr=args.learning_rate, eps=1e-5)

    shape = (args.num_steps, args.num_envs)
    obs = np.zeros((*shape, observation_size), dtype=np.float32)
    actions = np.zeros((*shape, action_size), dtype=np.float32)
    logprobs, rewards, values = np.zeros(shape), np.zeros(shape), np.zeros(shape)
    terminations, dones, valid = np.zeros(shape), np.zeros(shape), np.zeros(shape)

    hops = 0
    start = time.perf_counter()
    next_obs, _ = envs.reset(seed=args.seed)
    # True where the previous step ended an episode, so this step only resets that sub-env.
    resetting = np.zeros(args.num_envs, dtype=bool)
    while hops < args.total_timesteps:
        if args.anneal_lr:
            optimizer.param_groups[0]["lr"] = args.learning_rate * (1.0 - hops / args.total_timesteps)
        steps = 0
        while steps < args.num_steps and hops < args.total_timesteps:
            obs[steps], valid[steps] = next_obs, ~resetting
            with torch.no_grad():
                action, logprob, _, value = agent.get_action_and_value(torch.as_tensor(next_obs))
            actions[steps], logprobs[steps], values[steps] = action.numpy(), logprob.numpy(), value.flatten().numpy()
            next_obs, reward, terminated, truncated, infos = envs.step(action.numpy())
            rewards[steps], terminations[steps] = reward, terminated
            dones[steps] = resetting = np.logical_or(terminated, truncated)
            hops += int(valid[steps].sum())
            steps += 1
            for _, episode_return, episode_length in finished_episodes(infos):
                print(f"global_step={hops}, episodic_return={episode_return:.3f}, episodic_length={episode_length}")

        with torch.no_grad():
            next_value = agent.get_value(torch.as_tensor(next_obs)).flatten().numpy()
        advantage = advantages(
            rewards[:steps],
            values[:steps],
            next_value,
            terminations[:steps],
            dones[:steps],
            valid[:steps],
            args.gamma,
            args.gae_lambda,
        )
        returns = advantage + values[:steps]

        kept = valid[:steps].reshape(-1).astype(bool)
        b_obs = torch.as_tensor(obs[:steps].reshape(-1, observation_size)[kept])
        b_actions = torch.as_tensor(actions[:steps].reshape(-1, action_size)[kept])
        b_logprobs = torch.as_tensor(logprobs[:steps].reshape(-1)[kept], dtype=torch.float32)
        b_advantages = torch.as_tensor(advantage.reshape(-1)[kept], dtype=torch.float32)
        b_returns = torch.as_tensor(returns.reshape(-1)[kept], dtype=torch.float32)
        batch = len(b_obs)
        v_loss = torch.tensor(float("nan"))
        # A rollout of nothing but reset steps (possible with --num-steps 1) has nothing to learn from.
        for _ in range(args.update_epochs if batch else 0):
            for mb in np.array_split(rng.permutation(batch), min(args.num_minibatches, batch)):
                _, newlogprob, entropy, newvalue = agent.get_action_and_value(b_obs[mb], b_actions[mb])
                ratio = (newlogprob - b_logprobs[mb]).exp()
                mb_advantages = b_advantages[mb]
                if len(mb) > 1:
                    mb_advantages = (mb_advantages - mb_advantages.mean()) / (mb_advantages.std() + 1e-8)
                pg_loss = torch.max(
                    -mb_advantages * ratio, -mb_advantages * torch.clamp(ratio, 1 - args.clip_coef, 1 + args.clip_coef)
                ).mean()
                v_loss = 0.5 * ((newvalue.flatten() - b_returns[mb]) ** 2).mean()
                loss = pg_loss - args.ent_coef * entropy.mean() + args.vf_coef * v_loss
                optimizer.zero_grad()
                loss.backward()
                nn.utils.clip_grad_norm_(agent.parameters(), args.max_grad_norm)
                optimizer.step()
        elapsed = time.perf_counter() - start
        print(f"hops={hops}, batch={batch}, value_loss={v_loss.item():.4f}, hops_per_s={hops / elapsed:.1f}")
    envs.close()
    return agent


def main(argv: Sequence[str] | None = None) -> None:
    train(parse_args(argv))


if __name__ == "__main__":
    main()
