# slip-bench robustness --full: the statistics preset (the same keys as configs/robustness.yaml, every one
# checked). At every verdict point (family, magnitude, speed) each policy runs 200 seeds, the same seeds for
# every policy (paired runs), so the Wilson intervals and McNemar's test against tmm rest on >= 200 runs per
# speed (800 pooled over the four speeds). Seeds from 1000: disjoint from the development seeds 300-349.
# Runs: 6 row policies (4 model-based + 2 references) x 4 speeds x 5 points (undisturbed, ground std 2 and
# 4 cm, rolling ground 2 cm, field-mild) x 200 seeds = 24000 runs of <= 30 hops (720000 hops). At the
# measured 39 hops per core-second (see configs/robustness.yaml) that is <= 18500 core-s: about 2 h 35 min of
# wall time on 2 cores, 10 min on 32 Ray CPUs (--backend ray --ray-address ...); runs that fall stop early,
# so it is an upper bound. robustness.seeds=50 gives 200 runs per magnitude pooled over the speeds.
robustness:
  policies: [tmm, hmm, numerical, table]
  speeds_m_per_s: [10.0, 12.0, 13.0, 15.0]
  magnitudes:
    terrain_step_std_m: [0.02, 0.04]
    push_impulse_n_s: []
    observation_noise_std: []
    stiffness_error_std: []
    touchdown_angle_error_std_deg: []
    random_walk_std_m: [0.02]
    curb_down_m: []
    curb_up_m: []
    stairs_m: []
  mixes:
    field-mild: {field_preset: field-mild}
  reference_policies:
    tmm-sighted: {policy: tmm, env: {ground_preview: true}}
    tmm-energy-law: {policy: tmm, env: {apex_law: energy, apex_descent_ratio: 0.0, thrust_max_n: 3000.0}}
  seeds: 200
  first_seed: 1000
  hops: 30
  settle_hops: 4
  backend: local
  ray_address: null
  workers: 2

policy: {}

env: {}
