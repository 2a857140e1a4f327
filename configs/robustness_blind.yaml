# slip-bench robustness --config configs/robustness_blind.yaml: blind running at the paper's speeds. 200 paired
# seeds (from 1000, disjoint from the development seeds 300-349) at 13 and 15 m/s on independent bumps of
# 2 cm std and undisturbed, 30 hops: the model-based policies beside tmm-sighted (the same robot planning on
# the true floor) and tmm-predicted (the predicted apex law). 4800 runs; about 30-40 min on 2 cores.
# The same keys as configs/robustness.yaml, every one checked.
robustness:
  policies: [tmm, hmm, numerical, table]
  speeds_m_per_s: [13.0, 15.0]
  magnitudes:
    terrain_step_std_m: [0.02]
    push_impulse_n_s: []
    observation_noise_std: []
    stiffness_error_std: []
    touchdown_angle_error_std_deg: []
    random_walk_std_m: []
    curb_down_m: []
    curb_up_m: []
    stairs_m: []
  mixes: {}
  reference_policies:
    tmm-sighted: {policy: tmm, env: {ground_preview: true}}
    tmm-predicted: {policy: tmm, env: {apex_law: predicted}}
  seeds: 200
  first_seed: 1000
  hops: 30
  settle_hops: 4
  backend: local
  workers: 2
policy: {}
env: {}
