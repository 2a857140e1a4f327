# Analytic policy gains and the default evaluation. SI units; keys ending in _deg are degrees.
policy:
  kp_m_per_m_per_s: 0.08          # foot placement per m/s of speed error
  ki_m_per_m_per_s: 0.004         # per m/s summed over hops
  kd_m_per_m_per_s: 0.0
  braking_margin_deg: 3.0         # the spring is sized for an angle this far below the cap: room to brake
  integral_limit_m: 0.05
  speed_error_limit_m_per_s: 0.5  # the PID acts on the speed error saturated at this
  min_touchdown_angle_deg: 0.0
  raibert_stiffness_n_per_m: 7402.0   # HMM at Ts_specify = 0.2 s: m (pi / 0.2)^2
  numerical_criterion: time           # the paper's: stance time = 2 L0 sin(theta) / u

evaluation:
  policies: [tmm, hmm, numerical, table, raibert]
  profile: paper                  # paper: multistep 1..8 m/s; ultra: 1..15 m/s; braking: 15..1 m/s
  seeds: 3
  first_seed: 0
  workers: 2
  settle_hops: 8
  steady_window_hops: 5
  top_speed_tolerance: 0.1
