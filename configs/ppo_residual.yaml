# PPO residual on top of TMM (slip-bench train). Every hyperparameter lives here.
residual:
  stiffness_scale: 0.3        # stiffness = k_TMM * (1 + 0.3 a_k),  a_k in [-1, 1]
  angle_scale_deg: 3.0        # angle = theta_TMM + 3 deg * a_theta

ppo:
  total_timesteps: 23040      # hops: 45 rollouts of n_envs x n_steps = 512 (the shipped model's budget)
  n_envs: 2                   # one per core (SubprocVecEnv)
  n_steps: 256
  batch_size: 128
  n_epochs: 10
  learning_rate: 1.0e-3        # chosen on validation return: 188.0 vs 175.0 for 3e-4 in the same 9 min
  gamma: 0.9
  gae_lambda: 0.9
  clip_range: 0.2
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5
  log_std_init: -1.0
  net_arch: [64, 64]
  seed: 1000                  # evaluation seeds are 0, 1, 2: training never sees them

learner:
  algorithm: ppo
  action: residual

training:
  target_speed_range_m_per_s: [1.0, 15.0]
  speed_step_m_per_s: 1.0
  hops_per_step: 15
  hops_per_episode: 90
  randomize_mass_fraction: 0.0
  randomize_friction_fraction: 0.0
  randomize_leg_length_fraction: 0.0
  checkpoint_every_steps: 4000
  eval_every_steps: 4000
  eval_episodes: 1
  eval_profile: validation       # 1.5..13.5..1.5 m/s: model selection never sees a test profile
  eval_seed: 10000
  max_wall_time_s: 7200.0        # a safety net only: the shipped run ends at total_timesteps, on any machine
