# The paper's parameters. SI units; keys ending in _deg are degrees.
# The dataclass defaults in the code equal these values (tests/test_config.py checks it), so an
# installed package without this folder behaves the same.
robot:
  mass_kg: 30.0
  leg_rest_length_m: 0.6
  gravity_m_per_s2: 9.81

strategy:
  stance_time_specified_s: 0.2      # Ts_specify
  stance_time_min_s: 0.07           # leg inertia floor at very high speed
  # theta_max: 15 deg at low speed rising linearly to 30 deg by 3 m/s
  theta_max_speeds_m_per_s: [1.0, 3.0]
  theta_max_deg: [15.0, 30.0]

# The numerical stiffness study (`slip-bench stiffness`, the paper's Figures 5 and 6).
study:
  vertical_speed_m_per_s: -1.0          # vy0 at touchdown for the speed and angle sweeps
  forward_speed_range_m_per_s: [1.0, 15.0]
  forward_speed_count: 15               # 1, 2, ..., 15 m/s
  fixed_touchdown_angle_deg: 30.0       # second speed curve beside the strategy's angle
  angle_sweep_range_deg: [10.0, 35.0]
  angle_sweep_count: 26
  angle_sweep_speeds_m_per_s: [3.0, 6.0, 10.0, 15.0]
  vertical_sweep_range_m_per_s: [-3.0, -0.25]
  vertical_sweep_count: 12
  vertical_sweep_forward_speed_m_per_s: 10.0
  vertical_sweep_angle_deg: 30.0
  newton_rtol: 1.0e-6                   # relative residual at which a Newton search has converged
  error_bands_m_per_s: [[1.0, 3.0], [4.0, 9.0], [10.0, 15.0]]
