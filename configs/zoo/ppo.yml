# RL Baselines3 Zoo hyperparameters (rl_zoo3, `pip install -c constraints-cpu.txt -e ".[zoo]"`), e.g.
#   python -m rl_zoo3.train --algo ppo --env SlipHopperResidual-v0 --gym-packages slip_env \
#       --conf-file configs/zoo/ppo.yml -f logs/zoo --seed 0
#   python -m rl_zoo3.enjoy --algo ppo --env SlipHopperResidual-v0 --gym-packages slip_env \
#       -f logs/zoo --exp-id 0 -n 300 --no-render
#
# The PPO settings are those of configs/ppo_residual.yaml (`slip-bench train`); they were tuned for the
# residual env only, and the normalised base env's entry is an untuned starting point. What differs from
# `slip-bench train`: the zoo's episodes are the env's own resets (one random constant target speed in
# [target_speed_min_m_per_s, target_speed_max_m_per_s] per episode, `max_hops` hops), not the random
# multistep profiles of agents/train.py, and model selection uses the zoo's EvalCallback (--eval-freq).
# Timesteps are hops (one env step = one hop, ~30-50 ms of wall time).

default_ppo: &ppo
  policy: "MlpPolicy"
  n_envs: 2
  n_timesteps: !!float 6e4
  n_steps: 256
  batch_size: 128
  n_epochs: 10
  learning_rate: !!float 1e-3
  gamma: 0.9
  gae_lambda: 0.9
  clip_range: 0.2
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5
  policy_kwargs: "dict(log_std_init=-1.0, net_arch=[64, 64])"

# The residual on top of TMM: the action is already in [-1, 1]^2 and the observation is scaled by fixed
# reference values (agents/residual.py), so no VecNormalize.
SlipHopperResidual-v0:
  <<: *ppo
  env_kwargs:
    max_hops: 90

# The base env from scratch, with the normalised action space (normalize_actions=True maps [-1, 1]^2
# onto the SI bounds). Its observation is in SI units, so the zoo's VecNormalize scales it (its
# statistics are saved beside the model and loaded by rl_zoo3.enjoy).
SlipHopper-v0:
  <<: *ppo
  normalize: "{'norm_obs': True, 'norm_reward': False}"
  env_kwargs:
    normalize_actions: true
    max_hops: 90
