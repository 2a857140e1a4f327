residual:
  stiffness_scale: 0.3
  angle_scale_deg: 3.0
  observe_robot: true
ppo:
  total_timesteps: 92160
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
  seed: 1002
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
  checkpoint_every_steps: 4608
  eval_every_steps: 4608
  eval_episodes: 1
  eval_profile: validation
  eval_seed: 10000
  max_wall_time_s: 14400.0
  reward_speed_scale_m_per_s: 0.25
  energy_cost_weight: null
  eval_env: {}
learner:
  algorithm: ppo
  action: residual
  env_id: SlipHopper-v0
sac:
  learning_rate: 0.0003
  buffer_size: 100000
  learning_starts: 500
  batch_size: 256
  tau: 0.005
  gamma: 0.9
  train_freq: 1
  gradient_steps: 1
  log_std_init: -1.0
  net_arch:
  - 64
  - 64
robots:
  leg_rest_length_range_m:
  - 0.45
  - 0.9
  mass_range_kg:
  - 15.0
  - 60.0
  scale_with_leg:
  - thigh_length_m
  - leg_compression_max_m
  - apex_height_target_m
  - fall_height_m
  validation_robots:
  - - 0.5
    - 20.0
  - - 0.7
    - 40.0
  - - 0.85
    - 45.0
  - - 0.55
    - 55.0
randomization:
  terrain_step_std_m: []
  random_walk_std_m: []
  curb_m: []
  stairs_m: []
  flat_ground_probability: 0.0
  observation_noise_std: []
  stiffness_error_std: []
  touchdown_angle_error_std_deg: []
  push_impulse_n_s: []
  push_probability: []
  mass_scale: []
  friction_scale: []
  leg_length_scale: []
curriculum:
  enabled: false
  initial_scale: 0.25
  step: 0.25
  window_episodes: 20
  promote_fraction: 0.9
observation:
  history_hops: 0
  ground_estimate: false
  touchdown_timing: false
