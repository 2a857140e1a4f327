# slip-bench robustness: every policy under one disturbance at a time, its magnitude swept
# (slip_env/disturbances.py), x constant target speeds x seeds. SI units (magnitudes in each env keyword's
# unit). Every key is checked (evaluation/robustness/robustness_config.py); an unknown one is an error naming it.
# Every policy at a grid point runs the same seeded disturbance sequence (paired runs; McNemar vs tmm).
# Budget: <= 15 minutes on 2 cores. Measured (5 policies x 6 speeds x 1 seed x 30 hops, ground std 2 cm,
# uncontended 2-core machine): 39 hops per core-second, i.e. <= 30 / 39 = 0.77 core-s per 30-hop run and
# 0.51 per 20-hop scripted run. Per policy and speed: 19 random points (undisturbed + 16 magnitudes + 2 mixes)
# x seeds + 13 scripted points x 1 seed, so core-s = 5 x 6 x (19 x seeds x 0.77 + 13 x 0.51) = 439 seeds + 199.
# 2 cores x 900 s = 1800 core-s -> seeds <= 3.6; seeds 3: 1516 core-s = 13 min of wall time on 2 cores (an
# upper bound: a run that falls stops early). For statistics: --full (configs/robustness_full.yaml).
robustness:
  policies: [tmm, hmm, numerical, table, ppo-residual]
  speeds_m_per_s: [3.0, 6.0, 9.0, 12.0, 13.0, 15.0]
  magnitudes:                          # per disturbance; magnitude 0 (undisturbed) is run once and shared
    terrain_step_std_m: [0.01, 0.02, 0.04, 0.08]   # ground under each landing: normal std, clipped +-3 sigma
    push_impulse_n_s: [15.0, 30.0, 60.0]           # horizontal push on the body (30 kg: 0.5, 1, 2 m/s)
    observation_noise_std: [0.02, 0.05, 0.1]       # relative noise on the measured apex observation
    stiffness_error_std: [0.1, 0.2, 0.3]           # realised spring = command * (1 + std * z)
    touchdown_angle_error_std_deg: []              # not swept by default
    random_walk_std_m: [0.01, 0.02, 0.04]          # rolling ground: each landing the last one's + normal(std)
    curb_down_m: [0.02, 0.04, 0.06, 0.09, 0.12, 0.15]  # one persistent step down under landing scripted_step_hop + 1
    curb_up_m: [0.02, 0.04, 0.06, 0.09, 0.12, 0.15]    # ... and up
    stairs_m: [0.03]                               # five steps up of this rise, then five down
  push_probability: 0.5                # per hop, in the push cells
  seeds: 3
  first_seed: 0
  hops: 30                             # per run (fewer if it falls)
  settle_hops: 4                       # left out of the settled speed RMSE
  scripted_seeds: 1                    # curbs and stairs: deterministic but for the start's noise
  scripted_hops: 20
  scripted_step_hop: 8
  backend: local                       # local: a process pool; ray: Ray tasks (--ray-address for a cluster)
  ray_address: null
  workers: 2
  # Extra row policies beside the blind ones: a registered policy on the env with extra keywords; the same
  # seeds as every other row. tmm-sighted plans each landing on the true floor (privileged: the reference of
  # what the blind landing costs); tmm-energy-law is TMM on the earlier in-hop controller (the energy
  # apex law, a fixed 0.7 m apex, 3000 N of thrust).
  reference_policies:
    tmm-sighted: {policy: tmm, env: {ground_preview: true}}
    tmm-energy-law: {policy: tmm, env: {apex_law: energy, apex_descent_ratio: 0.0, thrust_max_n: 3000.0}}
  mixes:                               # named disturbance mixes (the env's field presets): one family each, at magnitude 1
    field-mild: {field_preset: field-mild}
    field-harsh: {field_preset: field-harsh}

# The analytic policies' gains (the same keys as configs/evaluation.yaml; omitted = its values).
policy: {}

# SlipHopperEnv keyword overrides for every cell (the nominal robot); the disturbances are the grid's.
env: {}
