# SAC residual on top of TMM (slip-bench train): stable-baselines3 SAC on SlipHopperResidual-v0's observation and
# action. The run's length, seed and env count are the ppo section's (the same budget as the PPO learners); the
# PPO-only keys there are unused. SAC's hyperparameters are SB3's defaults but for gamma (0.9, the PPO learners'
# horizon of a few hops, chosen on validation for them), the 64x64 network and log_std_init of the PPO learners,
# and learning_starts (500 hops of random residuals: a few episodes). None was tuned on a test profile.
residual:
  stiffness_scale: 0.3
  angle_scale_deg: 3.0

ppo:
  total_timesteps: 100000     # hops
  n_envs: 2                   # one per core (SubprocVecEnv)
  seed: 1000

sac:
  learning_rate: 3.0e-4
  buffer_size: 100000
  learning_starts: 500
  batch_size: 256
  tau: 0.005
  gamma: 0.9
  train_freq: 1
  gradient_steps: 1
  log_std_init: -1.0
  net_arch: [64, 64]

learner:
  algorithm: sac
  action: residual

training:
  target_speed_range_m_per_s: [1.0, 15.0]
  speed_step_m_per_s: 1.0
  hops_per_step: 15
  hops_per_episode: 90
  checkpoint_every_steps: 4000
  eval_every_steps: 4000
  eval_episodes: 1
  eval_profile: validation
  eval_seed: 10000
  max_wall_time_s: 540.0
