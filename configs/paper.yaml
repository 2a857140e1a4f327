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
