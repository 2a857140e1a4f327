# slip-bench sweep: robustness maps, policies x constant target speeds x robot parameters x seeds.
# SI units. Every key is checked (evaluation/sweep/sweep_config.py); an unknown one is an error naming it.
sweep:
  policies: [tmm, hmm, numerical, table, ppo-residual, ppo-generalist]
  speeds_m_per_s: [1.0, 3.0, 5.0, 7.0, 9.0, 11.0, 13.0, 15.0]
  leg_rest_lengths_m: [0.45, 0.6, 0.75, 0.9]
  masses_kg: [15.0, 30.0, 45.0, 60.0, 75.0]
  grid: cross              # cross: one parameter varied at a time through the nominal robot; full: every pair
  seeds: 1
  first_seed: 0
  hops: 20                 # per cell (fewer if it falls)
  settle_hops: 6           # left out of the settled speed RMSE
  # lengths scaled with the leg (a geometrically similar leg and hop)
  scale_with_leg: [thigh_length_m, leg_compression_max_m, apex_height_target_m, fall_height_m]
  backend: local           # local: a process pool; ray: Ray tasks (--ray-address for a cluster)
  ray_address: null
  workers: 2               # local processes, or CPUs of the Ray instance started here

# The analytic policies' gains (the same keys as configs/evaluation.yaml; omitted = its values).
policy: {}

# SlipHopperEnv keyword overrides for every cell: they define the nominal robot (omitted = hopper.yaml).
env: {}
