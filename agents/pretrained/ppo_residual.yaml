residual:
  stiffness_scale: 0.3
  angle_scale_deg: 3.0
ppo:
  total_timesteps: 23040
  n_envs: 2
  n_steps: 256
  batch_size: 128
  n_epochs: 10
  learning_rate: 0.001
  gamma: 0.9
  gae_lambda: 0.9
  clip_range: 0.2
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5
  log_std_init: -1.0
  net_arch:
  - 64
  - 64
  seed: 1000
training:
  target_speed_range_m_per_s:
  - 1.0
  - 15.0
  speed_step_m_per_s: 1.0
  hops_per_step: 15
  hops_per_episode: 90
  randomize_mass_fraction: 0.0
  randomize_friction_fraction: 0.0
  randomize_leg_length_fraction: 0.0
  checkpoint_every_steps: 4000
  eval_every_steps: 4000
  eval_episodes: 1
  eval_profile: validation
  eval_seed: 10000
  max_wall_time_s: 7200.0
