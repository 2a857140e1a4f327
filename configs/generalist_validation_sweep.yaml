# A validation sweep for generalist residuals (slip-bench sweep --config configs/generalist_validation_sweep.yaml
# --model ZIP --out DIR, then python benchmarks/generalist_criteria.py DIR/sweep.csv): the generalist's criteria on
# robots and speeds that are not the shipped sweep's cells, to compare training configs and seeds without
# looking at the test. Every robot is off the shipped grid (which varies the leg at 30 kg and the mass at
# 0.6 m); the speeds are the training range's low end and half-way speeds no test profile holds.
# Of a multi-seed training, the shipped seed is the one whose best-on-validation model has the fewest
# cells here above TMM + 0.02 m/s (a fall counts as one), ties broken by the lower mean settled RMSE:
# the seed is chosen by the criteria, on validation robots.
sweep:
  policies: [tmm, ppo-generalist]
  speeds_m_per_s: [1.0, 1.5, 2.5, 6.5, 10.5, 14.5]
  leg_rest_lengths_m: [0.55, 0.7, 0.85]
  masses_kg: [20.0, 40.0, 58.0]
  grid: full
  seeds: 1
  first_seed: 0
  hops: 20
  settle_hops: 6
  scale_with_leg: [thigh_length_m, leg_compression_max_m, apex_height_target_m, fall_height_m]
  backend: local
  ray_address: null
  workers: 1               # one core: the other is training

policy: {}
env: {}
