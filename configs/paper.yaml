# The paper's touchdown strategy and stiffness study. SI units; keys ending in _deg are degrees.
# These values override the defaults of the Python models (slip_model/params.py, evaluation/study/study_config.py),
# the one source of defaults. The strategy lives here only (the env, the policies and the study read it);
# the robot's mass, leg length and gravity live in configs/hopper.yaml (hopper section) only.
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
