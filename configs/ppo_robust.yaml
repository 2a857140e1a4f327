# PPO residual on top of TMM trained under randomisation (slip-bench train --config configs/ppo_robust.yaml):
# the robust track's ppo-residual (configs/rl_benchmark_robust.yaml) and the source of the shipped ppo-robust
# (agents/pretrained/ppo_robust.zip, once trained on the final in-hop controller: docs/robust_track.md).
# The PPO hyperparameters and the residual are ppo-residual's (configs/ppo_residual.yaml); what differs is the
# world of each training episode (randomization), what the learner sees (observation) and its validation env.
residual:
  stiffness_scale: 0.3        # stiffness = k_TMM * (1 + 0.3 a_k),  a_k in [-1, 1]
  angle_scale_deg: 3.0        # angle = theta_TMM + 3 deg * a_theta

ppo:
  total_timesteps: 36864      # hops: 72 rollouts of n_envs x n_steps = 512 (1.6 x ppo-residual's budget)
  n_envs: 2                   # one per core (SubprocVecEnv)
  n_steps: 256
  batch_size: 128
  n_epochs: 10
  learning_rate: 1.0e-3
  gamma: 0.9
  gae_lambda: 0.9
  clip_range: 0.2
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5
  log_std_init: -1.0
  net_arch: [64, 64]
  seed: 1000                  # seeds 1000-1004 with --seeds 5; the robust track's test seeds start at 20000

learner:
  algorithm: ppo
  action: residual

training:
  target_speed_range_m_per_s: [1.0, 15.0]
  speed_step_m_per_s: 1.0
  hops_per_step: 15
  hops_per_episode: 90
  checkpoint_every_steps: 4608
  eval_every_steps: 4608
  eval_episodes: 1
  eval_profile: validation       # 1.5..13.5..1.5 m/s, under the mix below: model selection on a disturbed episode
  eval_seed: 10000
  # Validation only: a mix inside the training ranges and none of the test mixes (field-mild, field-harsh).
  eval_env: {terrain_step_std_m: 0.015, observation_noise_std: 0.02, stiffness_error_std: 0.08,
             touchdown_angle_error_std_deg: 0.5, push_impulse_n_s: 15.0, push_probability: 0.2}
  max_wall_time_s: 36000.0       # a safety net only: a run ends at total_timesteps, on any machine

# Per episode, uniform in [low, high] ([] = off); one ground family per episode (agents/randomization.py).
# Every top is at or below the robust track's held-out test magnitudes, and stairs are left out altogether
# (the held-out family).
randomization:
  terrain_step_std_m: [0.0, 0.04]      # independent bumps (test: field-harsh 4 cm, the family 8 cm)
  random_walk_std_m: [0.0, 0.02]       # rolling ground (test: 4 cm)
  curb_m: [0.0, 0.09]                  # one curb up or down under a random landing (test: 15 cm each way)
  stairs_m: []                         # held out of training
  flat_ground_probability: 0.2         # a fifth of the episodes on the nominal floor (flat tracking stays trained)
  observation_noise_std: [0.0, 0.05]   # test: field-harsh 5 %, the family 10 %
  stiffness_error_std: [0.0, 0.2]      # test: field-harsh 20 %, the family 30 %
  touchdown_angle_error_std_deg: [0.0, 2.0]   # test: field-harsh 2 deg
  push_impulse_n_s: [0.0, 40.0]        # test: field-harsh 40 N s, the family 60 N s
  push_probability: [0.0, 0.3]         # test: field-harsh 0.3, the family 0.5
  mass_scale: [0.9, 1.1]               # hidden payload: MuJoCo's masses scaled, TMM not told
  friction_scale: [0.8, 1.25]          # hidden floor friction
  leg_length_scale: [0.95, 1.05]       # a similar leg, TMM plans for it

curriculum:
  enabled: false               # the magnitude curriculum (agents/randomization.py) is off: the residual starts at TMM,
                               # which holds the mild end of every range

# A blind robot's proprioception: the last 3 hops' observations and residuals. The controller's floor estimate
# and touchdown timing stay off, so the policy runs in any plain env loop (with them, each hop's info must reach
# policy.observe_hop(info)).
observation:
  history_hops: 3
  ground_estimate: false
  touchdown_timing: false
