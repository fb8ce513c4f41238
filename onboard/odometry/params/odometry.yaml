# polibot-odometry parameters (read with polibot::core::ParamReader; every key required).
rate_hz: 100.0                 # filter step = the sensor frame rate
publish_hz: 50.0               # POLIBOT_POSE
state_publish_hz: 10.0         # POLIBOT_ODOMETRY (the full estimate, 580 B: at 50 Hz 14 MB of an
                               # 8-minute demo log; the planner reads only its hazard flag)
stale_timeout_s: 0.1           # an encoder / IMU frame older than this is stale
align_s: 5.0                   # rest time at start-up for the gyro bias, roll and pitch
align_max_speed_m_s: 0.05      # alignment tolerates a slow creep (motors off on a slope) ...
align_max_rate_rad_s: 0.05     # ... but no rotation (raw gyro, bias and noise included)
stationary_speed_m_s: 0.002    # both track speeds below this = at rest (alignment, zero-velocity update)
zupt_max_rate_rad_s: 0.03      # ... and the bias-corrected gyro below this
steady_track_accel_m_s2: 0.05  # track speed changing slower than this (over 0.5 s) ...
steady_yaw_rate_rad_s: 0.1     # ... and turning slower than this: the accelerometer is a tilt reference
fuse_fixes: true               # false: a fix on POLIBOT_POSE_FIX only initialises (pure dead reckoning after)
fix_max_age_s: 1.0             # fixes older than this at arrival are rejected (counted)
max_position_std_m: 100.0      # divergence: re-initialise above this horizontal sigma
max_consecutive_failures: 20   # divergence: re-initialise after this many failing steps in a row

vehicle:
  sprocket_radius_m: 0.1       # R, W1 diameter 200 mm (thesis section 3.2.1)
  gear_ratio: 30.0             # tau (section 3.2.1)
  encoder_counts_per_rev: 4096 # quadrature counts per motor revolution (firmware/can/polibot.dbc)
  track_gauge_m: 0.615         # B (= onboard/suspension/params/polibot_geometry.yaml track_gauge_mm)

initial_pose:
  source: fix                  # fix: the first POLIBOT_POSE_FIX; params: x_m, y_m, yaw_rad below
  yaw_when_fix_has_none: wait  # first fix without yaw (GNSS): wait for one with yaw; params: yaw_rad below
  x_m: 0.0
  y_m: 0.0
  yaw_rad: 0.0
  position_std_m: 0.05         # used with source: params
  yaw_std_rad: 0.01
  attitude_std_rad: 0.01
  gyro_bias_std_rad_s: 0.00003 # after alignment: 5 s at 100 Hz of 0.002 rad/s gyro noise gives 0.002/sqrt(500) = 9e-5 (issue 12 tuning: 5e-4 let the track measurements drag the z bias, 0.36 rad yaw error over 220 m)
  accel_bias_std_m_s2: 0.05
  slip_std: 0.1

filter:
  gravity_m_s2: 9.81           # the simulator's g; set to the local value on the rover
  gyro_noise_density: 0.0002   # rad/s/sqrt(Hz) (0.002 rad/s per sample at 100 Hz)
  gyro_bias_walk: 0.000001     # rad/s/sqrt(s)
  accel_bias_walk: 0.01        # m/s^2/sqrt(s): slow f_x offsets go to the bias, not to a_x
  jerk_density: 0.5            # m/s^3/sqrt(Hz)
  accel_time_constant_s: 0.5
  speed_density: 0.01          # m/s/sqrt(Hz)
  slip_walk: 0.05              # 1/sqrt(s)
  slip_min_speed_m_s: 0.05     # slips are held (not observable) below this track speed
  slip_time_constant_s: 2.0    # slips revert to 0 with this time constant: the common mode (both tracks) is weakly observable without fixes
  lateral_fraction: 0.3        # sideslip as position noise, fraction of |v_x| per sqrt(Hz)
  position_floor_density: 0.0001
  track_speed_noise_m_s: 0.005
  kinematic_noise_m_s: 0.01
  common_slip_noise_m_s: 0.01  # soft prior h_l S_l + h_r S_r = 0 (m/s) while turning: the common slip is weakly observable (issue 12 tuning; 0 = off)
  common_slip_min_yaw_rate_rad_s: 0.005 # ... applied while the rover turns at least this fast (gyro)
  gyro_noise_rad_s: 0.002
  accel_noise_m_s2: 0.3        # incl. vibration of the hull
  hard_accel_threshold_m_s2: 0.5
  zupt_speed_noise_m_s: 0.002
  gate_tracks: 10000.0        # only absurd innovations: the tracks are the primary sensor (a tight gate locks the filter out)
  gate_accel: 40.0
  gate_fix_2dof: 13.8          # p = 0.999
  gate_fix_3dof: 16.3          # p = 0.999
  slip_min: -1.0
  slip_max: 1.0

hazard:
  slip_level: 0.8              # immobilization: a driven track's slip above this ...
  hold_s: 2.0                  # ... for this long
  clear_level: 0.5             # cleared when every driven track is below this
  min_track_speed_m_s: 0.03
