# slip-bench robustness --config configs/robustness_blind_field.yaml: the field-mild mix at 10 and 12 m/s.
# 200 paired seeds from 5000 (never used while developing), 30 hops at a constant target; the four
# model-based policies beside tmm-sighted (the same robot planning each landing on the true floor).
robustness:
  policies: [tmm, hmm, numerical, table]
  speeds_m_per_s: [10.0, 12.0]
  magnitudes:
    terrain_step_std_m: []
    push_impulse_n_s: []
    observation_noise_std: []
    stiffness_error_std: []
    touchdown_angle_error_std_deg: []
    random_walk_std_m: []
    curb_down_m: []
    curb_up_m: []
    stairs_m: []
  mixes: {field-mild: {field_preset: field-mild}}
  reference_policies:
    tmm-sighted: {policy: tmm, env: {ground_preview: true}}
  seeds: 200
  first_seed: 5000
  hops: 30
  settle_hops: 4
  backend: local
  workers: 2
policy: {}
env: {}
