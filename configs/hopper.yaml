# SlipHopper-v0: the MuJoCo hopper, its in-hop controller and the env. SI units (one exception:
# hip_damping_n_m_s_per_deg, the paper's unit). These values override the defaults of the Python
# models in slip_env/config/ (the one source of defaults): edit any of them, or delete a key to fall
# back to its default; an unknown key or an out-of-range value is an error naming this file and the key.
# Override on the command line or as a gym.make keyword: env.max_hops=50 (or max_hops=50 in gym.make).
# The robot's mass, leg length and gravity live here only (hopper section); the touchdown strategy
# lives in configs/paper.yaml only.
hopper:
  mass_kg: 30.0                    # body
  body_pitch_inertia_kg_m2: 2.5    # ~ a 1 m x 0.2 m box of 30 kg: leg swing tilts it little
  body_to_leg_mass_ratio: 20.0     # leg 1.5 kg, split evenly over thigh and shank
  leg_rest_length_m: 0.6           # hip to foot contact point
  thigh_length_m: 0.3
  foot_radius_m: 0.003             # small: a rolling sphere moves the SLIP pivot by radius * sweep
  gravity_m_per_s2: 9.81
  friction_coefficient: 0.75       # paper: 0.8 static / 0.75 dynamic; MuJoCo has one: the dynamic one
  leg_damping_n_s_per_m: 10.0
  hip_damping_n_m_s_per_deg: 1.0e-6
  leg_compression_max_m: 0.25      # hard stop of the prismatic joint
  leg_extension_max_m: 0.05
  timestep_s: 5.0e-5               # stance and near events: resolves the contact (see HopperConfig)
  flight_timestep_s: 5.0e-4        # far from any event, in flight
  integrator: Euler
  friction_cone: elliptic           # MuJoCo's elliptic friction cone: no pyramid-edge coupling of normal and friction
  contact_timeconst_s: 1.0e-4      # MuJoCo's floor of 2 x timestep_s: the stiffest ground it allows
  contact_dampratio: 1.5           # a little overdamped
  contact_impedance_min: 0.5       # MuJoCo solimp: soft below ...
  contact_impedance_width_m: 6.0e-5  # ... 60 um of penetration, 0.95 beyond: a light load keeps its contact
  friction_impratio: 10.0          # friction constraints 10x harder than normal ones: no creep

controller:
  control_period_s: 1.0e-3         # hip torques are held for this long (zero-order hold)
  swing_kp_n_m_per_rad: 300.0
  swing_kd_n_m_s_per_rad: 20.0
  swing_torque_max_n_m: 250.0
  retraction_speed_ratio: 1.0      # swing-leg retraction: 1 = foot ground speed zero at touchdown
  retraction_offset_max_rad: 0.45  # the leg waits at most this far ahead of the touchdown angle
  retraction_time_s: 0.06          # nominal run-up of the retraction (offset = rate * time / 2)
  pitch_kp_n_m_per_rad: 300.0       # on pitch - pitch_0 (slip_env/controller/stance.py); Kd on H / I_body
  pitch_kd_n_m_s_per_rad: 100.0
  pitch_torque_max_n_m: 200.0
  leg_servo_kp_n_per_m: 200000.0
  leg_servo_damping_ratio: 1.0
  leg_retraction_m: 0.1
  leg_extension_lead_s: 0.06       # the leg extends to rest length this long before touchdown
  landing_window_s: 0.03           # soft landing: the foot is brought down to rest within this time ...
  landing_speed_ratio: 1.0         # ... the leg shortening at this fraction of the hip's approach speed
  landing_late_speed_ratio: 0.9    # ... and past the predicted instant at this fraction, so that it comes down;
  landing_release_height_m: 1.0e-4 # the servo lets the shank go this close to the floor
  retraction_late_speed_ratio: 0.0 # past a predicted touchdown that has not come, the leg rotates at this x the foot-stilling rate
  ground_estimate_deadband_m: 3.0e-3 # the floor estimate moves only by more than this (flat ground: exactly 0)
  traction_margin_rad: 0.2         # a compressing leg beyond the friction cone: the ground force leaned this far inside it
  thrust_height_gain: 1.0
  thrust_max_n: 6000.0             # the rebound's push limit: a 2 cm floor's late landings at 13-15 m/s need it (docs/design.md)
  apex_law: predicted              # energy: the whole-body energy balance of the push; predicted: the push whose predicted liftoff reaches the apex (see ControllerConfig)
  thrust_pull_max_fraction: 0.5    # apex_law predicted: the rebound may hold back at most this fraction of the spring
  ground_preview: false            # privileged reference only: plan each landing on the true floor (see ControllerConfig)

env:
  stiffness_min_n_per_m: 1000.0
  stiffness_max_n_per_m: 100000.0
  touchdown_angle_min_rad: 0.0
  touchdown_angle_max_rad: 0.7
  apex_height_target_m: 0.7
  apex_descent_ratio: 0.3          # the apex rises with speed so that a landing comes down at least this steep (vz / vx)
  target_speed_min_m_per_s: 0.5
  target_speed_max_m_per_s: 8.0
  initial_speed_noise_m_per_s: 0.3
  initial_height_noise_m: 0.01
  max_hops: 1000
  reward_speed_weight: 1.0
  reward_speed_scale_m_per_s: 0.5
  reward_sweep_weight: 0.5
  reward_height_weight: 0.2
  reward_height_scale_m: 0.05
  reward_alive_weight: 0.1
  energy_cost_weight: 0.0    # reward_energy = -weight x the hop's positive actuator work / (m g L0); 0 = off
  termination_penalty: 10.0
  fall_height_m: 0.3
  fall_pitch_rad: 0.8
  foot_slip_max_m: 0.05
  apex_time_cap_s: 2.0
  render_fps: 30
  render_width: 480
  render_height: 360

# Disturbances (slip_env/disturbances.py): the world is not the model. All off (0) by default; each is
# drawn per hop from the reset(seed) generator and reported in info (see DisturbanceConfig).
disturbances:
  terrain_step_std_m: 0.0              # ground height under each landing: normal, this std, clipped +-3 sigma
  push_impulse_n_s: 0.0                # horizontal impulse on the body, random sign and moment ...
  push_probability: 0.0                # ... with this probability per hop
  observation_noise_std: 0.0           # relative noise on the measured apex observation elements
  stiffness_error_std: 0.0             # realised spring = command * (1 + std * z)
  touchdown_angle_error_std_deg: 0.0   # landed angle = command + offset (deg std)
  field_preset: none                   # a named mix of the keys above (slip_env.disturbances.FIELD_PRESETS): field-mild, field-harsh
