# polibot-sim parameters (read with polibot::core::ParamReader; every key required).
# The "of 16 within +-35 %" counts in the comments below were measured at the 1 ms step; the ride
# scenarios run at 0.25 ms since 2026-12-24 (converged): the counts there are in sim/README.md
# "At the converged step" (default 6, taut-belt overlay 9).
# The linkage geometry is NOT here: it comes from the shared geometry file
# (onboard/suspension/params/polibot_geometry.yaml), one source of truth with the suspension model.
vehicle:
  total_mass_kg: 97.0                 # section 4.2.4.1 (measured, = multibody)
  inertia_kg_m2: [8.1, 6.3, 10.1]     # Table 4.12 Ixx, Iyy, Izz (whole vehicle, about the CoG)
  arm_mass_kg: [2.5, 1.2, 1.2, 1.5]   # FSA (+W2, W3), BFA (+W4), BRA (+W5), RSA (+W6); ASSUMED
  arm_gyration_m: 0.06
  spring_damping_n_s_m: 800.0         # 0.8 N s/mm (section 4.2.4.2)
  # S1 (middle), S2 (rear), S3 (front) preloads of the multibody model (section 4.2.4.2:
  # front 180 N, middle 130 N, rear 0 N); -1 would take the geometry file's (Table 4.6) values.
  spring_preload_n: [130.0, 0.0, 180.0]
  spring_min_length_fraction: 0.45    # bump stop at 0.45 L_max (not stated; beyond the static range)
  max_arm_travel_deg: 11.5            # arm travel stops around the calibration pose (not stated; DESIGN)
  belt_stiffness_n_m: 300000.0        # steel-cord belt E*A/L: 550 MPa x 120x9 mm^2 / 2 m (Table 3.11 data)
  # Tension at L_nom; settles to ~450 N at rest. Calibrated 2026-12-24 to Table 4.7 (the smallest
  # largest deviation of the static pose, 1.74 %, tools/sim_calibration/calibrate_pretension.sh;
  # 600 N gave 2.48 %). The thesis gives no equivalent-belt tension (its multibody runs start
  # from 150 N, which this model's reconstructed levers cannot hold at the Table 4.7 pose).
  belt_pretension_n: 720.0
  belt_mass_kg: 3.0
  sprocket_radius_m: 0.1              # W1 diameter 200 mm (section 3.2.1)
  span_modulus_max_n_m2: 150000.0     # belt span between wheels: tension/bending compliance cap
  # Taut-string spans (issue 15, vehicle.cpp span_taut): the span rides over the upper convex hull
  # of the terrain above its chord, kink forces from the tension, the detour lengthens the belt
  # (T += k_belt x detour). OFF: measured 2026-12-23 (sim/README.md "Ride validation") 8 of 16
  # ride RMS figures within +-35 % alone, as without it; 9 of 16 with implicit_arms and
  # contact_damping_time_s 0.01, but that set raised the demo's drift from 1.5 % to 10 %.
  span_taut_string: false
  # The locked vehicle's belt as a fixed loop (vehicle.hpp): taut spans and no envelope ramps in
  # locked runs only. OFF: measured 2026-12-23 (full validate) 11 of 16 ride RMS figures within
  # +-35 % and all four unlocked/locked ratios below 1 (0.47, 0.91, 0.45, 0.63), but the ramps
  # and capped spans it drops are just as unphysical on the unlocked vehicle, and dropped on both
  # (taut spans, envelope 0) the count is 8 and the ditch ratio 1.16: per lock state it is a fit
  # to the score, not a model (sim/README.md "Ride validation").
  locked_belt_fixed_loop: false
  # Track-rubber contact damping c = t_c x contact tangent stiffness (Table 3.11: the track force
  # fields' damping is 0.01 x their stiffness, i.e. t_c = 0.01 s); 0 = the material damping only.
  # Needs implicit_arms (explicit arms cap contact damping at 0.4 m / dt). OFF (see above).
  contact_damping_time_s: 0.0
  belt_bridge_m: 0.12                 # belt under a road wheel spans pits narrower than this as a taut chord (DESIGN)
  belt_envelope_slope: 0.6            # ...and runs over sharp corners as ramps of at most this slope (DESIGN)
  # Load-dependent belt wrap (issue 15; vehicle.cpp wrap_update / wrap_solve, sim/README.md):
  # instead of the fixed slope above, the belt under each road wheel leaves a corner at the angle
  # a, sin a = N / (sides T) (string of tension T with a point load N); time > 0: from the last
  # steps' wheel load and tension low-passed with this time constant, 0: solved within the step.
  # OFF: measured 2026-12-23 (validate, full) 7 of 16 within +-35 % (8 off); the locked ditch VA
  # falls to 0.034 (0.221 off, thesis 0.80): the belt holds the tipping rigid rover up.
  belt_wrap_from_load: false
  belt_wrap_sides: 2.0
  belt_wrap_time_s: 0.02
  bristle_stiffness_n_m: 20000.0      # lateral stiction bristle per track half (holds a parked rover)
  bristle_damping_n_s_m: 300.0
  # true: the lateral bristles hold only what the along-track friction leaves of mu_s N (friction
  # circle, vehicle.hpp; sim/README.md); false: the full mu_s N sideways, so a skid-steer turn on
  # sand cannot break away (turn on the spot at 0.3 rad/s: 0.04 deg/s on sand, 6.2 on paved; with
  # the circle 1.3 and 9.2). OFF for now: with it polibot-odometry (tuned on this model) drifts
  # 4.4-5.7 % in make demo (goal <= 2 %) and the terrain model needs retraining (sim/README.md).
  bristle_friction_circle: false
  wheel_samples: 24                   # terrain samples across each wheel's footprint
  span_samples: 10                    # terrain samples along each belt span
  # Backward-Euler arm coupling (removes the light arms' 1 ms numerical mode; vehicle.cpp). OFF by
  # default, measured 2026-12-20 (polibot-sim validate, full): 8 of 16 ride RMS figures within
  # +-35 % of Tables 4.14-4.17 with it and without it, but on the demo map it raises the straight-
  # driving track slip (truth mean 0.157 vs 0.133) and polibot-odometry's dead-reckoning drift from
  # 1.2 % to 4.9 % of distance; with terrain feedback on the demo then stalls (41 immobilization
  # hazards). Kept as an option (make bench's trade-off table times both).
  implicit_arms: false
  # Chordal (shoe-pitch) excitation at W3/W6 and the sprocket: the bushing pitch is 0.026 m
  # (section 3.2.1). OFF (0): measured, it takes the strips VA rms from 0.047/0.095 to 0.096/0.27
  # (thesis 0.049/0.100) and leaves the locked ditch at 0.21 (thesis 0.80); sim/README.md.
  shoe_pitch_m: 0.0
  sprocket_teeth: 17                  # section 3.2.1
  belt_base_thickness_m: 0.008        # base under the 20 mm treads (section 3.2.1)
  solver_iterations: 10                # sequential-impulse iterations (20 changes the validation metrics by < 5 %, costs 25 % RTF)
  motor:                              # 350 W, 24 V brushed DC (section 3.2.1); constants ASSUMED
    kt_nm_a: 0.06                     #   for a 350 W / 24 V / ~3800 rpm no-load motor
    ke_v_s_rad: 0.06
    resistance_ohm: 0.25
    gear_ratio: 30.0                  # tau (section 3.2.1)
    efficiency: 0.85                  # eta_motor (thesis constants)
    rotor_inertia_kg_m2: 0.00015
    coulomb_friction_nm: 0.02
    viscous_friction_nm_s: 0.00002

# Ground materials. Hard ground friction 0.9 / 0.7 (section 4.2.4.2 contact, v_s 0.1, v_f 0.5 m/s).
# contact_pressure_modulus: p = k z for hard ground (track rubber compliance); sand uses Bekker
# k_c, k_phi with n = 1 (thesis regolith values, read as standard Bekker units).
materials:
  paved:
    track_width_m: 0.127
    contact_pressure_modulus_n_m3: 2.2e7
    damping_n_s_m: 800.0
    mu_static: 0.9
    mu_dynamic: 0.7
    v_stiction_m_s: 0.1
    v_friction_m_s: 0.5
    rolling_resistance: 0.04
    roughness_rms_m: 0.0003
    roughness_corr_m: 0.05
  gravel:
    track_width_m: 0.127
    contact_pressure_modulus_n_m3: 4.0e6
    damping_n_s_m: 600.0
    mu_static: 0.75
    mu_dynamic: 0.6
    v_stiction_m_s: 0.15
    v_friction_m_s: 0.6
    rolling_resistance: 0.07
    roughness_rms_m: 0.002
    roughness_corr_m: 0.03
  sand:
    track_width_m: 0.127
    bekker_k_c_n_m2: 1400.0
    bekker_k_phi_n_m3: 820000.0
    damping_n_s_m: 300.0
    mu_static: 0.6
    mu_dynamic: 0.5
    v_stiction_m_s: 0.25
    v_friction_m_s: 0.8
    rolling_resistance: 0.11
    roughness_rms_m: 0.001
    roughness_corr_m: 0.1

sensors:
  rate_hz: 100.0
  accel_noise_m_s2: 0.03
  accel_bias_m_s2: 0.05
  gyro_noise_rad_s: 0.002
  gyro_bias_rad_s: 0.003
  current_noise_a: 0.05
  current_bias_a: 0.05
  voltage_noise_v: 0.01
  force_noise_n: 1.0
  force_bias_n: 2.0
  torque_noise_nm: 0.05
  torque_bias_nm: 0.05
  pose_noise_m: 0.02
  pose_yaw_noise_rad: 0.005
  imu_position_m: [0.0, 0.0, -0.05]

battery_voltage_v: 25.2
battery_resistance_ohm: 0.03
ambient_temperature_c: 20.0
motor_thermal_resistance_k_w: 1.5
motor_thermal_time_s: 600.0
watchdog_timeout_s: 0.3
pose_rate_hz: 50.0
patch_rate_hz: 2.0
patch_size_m: 40.0
# A full patch (POLIBOT_TERRAIN_PATCH) every this many s, in between only the changed cells
# (POLIBOT_TERRAIN_PATCH_DELTA); 0 = full patches only (as before the deltas). --patch-keyframe-s.
# 10 s: a keyframe is ~100 kB, a delta ~0.5 kB; every 5 s the keyframes were 9.6 MB of an
# 8-minute demo log, every 10 s 4.8 MB. Not longer: after a lost delta (a UDP drop under load) the
# receivers ignore deltas until the next keyframe, and the suspension falls back to flat ground
# 2 s after its last good patch; a late joiner (restart, lcm-spy) waits for the next keyframe too.
patch_keyframe_s: 10.0
# Every patch a full one for the first this many s: the onboard processes start with the simulator
# but are ready a few sim seconds later (init at 8x pace), their first patch must not wait for the
# next keyframe (measured: the planner missed the first keyframe and drove 5 s without one).
patch_keyframe_startup_s: 10.0
