# slip-bench rl-benchmark --robust: the robust track. Learners trained under randomisation (each row's training
# config beside this file: agents/randomization.py, agents/hop_history.py), tested beside the analytic policies
# and the shipped flat-trained ppo-residual on held-out disturbances: test seeds from 20000 (training uses
# 1000-1005 and 10000), every family's top magnitude at or above the top of its training range, and stairs
# never trained on (all checked when the file is loaded: evaluation/rl_benchmark/robust_config.py).
# Paired runs: every row meets the same seeded disturbance sequence at each condition, speed and seed; a
# learner's runs are split over its 5 seeds (test seed index i on seed i mod 5), so each row holds 200 runs per
# mix band and per family top, each paired with TMM's.
#
# Budget (measured on this 2-core machine, shared with other jobs: docs/robust_track.md):
# - training: 10 runs (2 learners x 5 seeds) x 36864 hops at 27 s per 1000 hops (2 env processes a run)
#   = 10 x 1000 s = 2.8 h, one run at a time;
# - evaluation: 7 rows x (mixes 2 x 2 bands x 200 runs x 30 hops + 8 families x (200 x 20 + 2 x 40 x 20) hops)
#   = 7 x 68800 = 481600 hops at most (runs that fall stop early), at about 30 hops per core-second = 2.2 h on
#   2 cores, plus the flat profiles (12 models x 3 profiles x 3 seeds x <= 300 hops);
# about 5 h in all on 2 cores (--backend ray --ray-address ... spreads both over a cluster).
robust_track:
  learners:                        # row name: training config beside this file (its learner section names the policy)
    ppo-residual-robust: ppo_robust.yaml
    ppo-scratch-robust: ppo_scratch_robust.yaml
  seeds: 5                         # per learner, from its ppo.seed (1000..1004)
  total_timesteps: 36864           # hops a run: 72 rollouts of 512 (1.6 x the flat ppo-residual's 23040)
  eval_every_steps: 4608           # validation points of the learning curves (and the best-model choice)
  max_wall_time_s: 72000.0         # a safety net only: the budget is in hops
  training_overrides: {}
  policies: [tmm, hmm, numerical, table, ppo-residual]   # ppo-residual: the shipped, flat-trained model
  profiles: [paper, ultra, braking]
  profile_seeds: 3
  mixes: [field-mild, field-harsh]
  mix_speed_bands:                 # a band pools its speeds: 4 speeds x 50 seeds = 200 runs
    "3-9": [3.0, 5.0, 7.0, 9.0]
    "10-15": [10.0, 12.0, 13.0, 15.0]
  mix_seeds: 50
  mix_hops: 30
  families:                        # the robustness job's families, a sweep each (its last value the top)
    terrain_step_std_m: [0.02, 0.04, 0.08]
    push_impulse_n_s: [15.0, 30.0, 60.0]
    observation_noise_std: [0.02, 0.05, 0.1]
    stiffness_error_std: [0.1, 0.2, 0.3]
    random_walk_std_m: [0.01, 0.02, 0.04]
    curb_down_m: [0.04, 0.09, 0.15]
    curb_up_m: [0.04, 0.09, 0.15]
    stairs_m: [0.01, 0.02, 0.03]
  family_speeds: [3.0, 6.0, 9.0, 12.0]
  family_seeds: 50                 # at each family's top: 4 speeds x 50 seeds = 200 runs
  sweep_seeds: 10                  # at the lower magnitudes (the robustness score's sweep): 40 runs
  family_hops: 20
  scripted_step_hop: 5             # curbs and stairs from landing 6 (stairs: 5 up, 5 down, then flat)
  push_probability: 0.5
  first_test_seed: 20000
  settle_hops: 4
  held_out_family: stairs
  bootstrap_samples: 2000
  bootstrap_seed: 0
  backend: local                   # local: processes here; ray: Ray tasks (ray_address for a cluster, private network)
  ray_address: null
  workers: 1                       # training runs at a time (each uses ppo.n_envs = 2 env processes)

# --quick: the same code path at tiny budgets (CI runs it: tests/test_rl_benchmark_robust.py).
quick:
  seeds: 2
  total_timesteps: 128
  eval_every_steps: 128
  training_overrides: {ppo.n_envs: 1, ppo.n_steps: 64, ppo.batch_size: 64, ppo.n_epochs: 2}
  policies: [tmm, ppo-residual]
  profiles: [paper]
  profile_seeds: 1
  mix_speed_bands: {"3-9": [6.0], "10-15": [12.0]}
  mix_seeds: 2
  mix_hops: 8
  families:
    terrain_step_std_m: [0.04, 0.08]
    push_impulse_n_s: [60.0]
    random_walk_std_m: [0.04]
    curb_up_m: [0.15]
    stairs_m: [0.03]
  family_speeds: [6.0]
  family_seeds: 2
  sweep_seeds: 1
  family_hops: 8
  scripted_step_hop: 2
  bootstrap_samples: 200
  workers: 2                       # two runs of one env each at a time, two evaluation processes
