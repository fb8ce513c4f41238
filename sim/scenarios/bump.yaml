# Sinusoidal bump Eq. 4.12 (H 35 mm, W 70 mm) at 0.55 m/s, 900 mm of flat before it (Table 4.14).
name: bump
seed: 1
# Window (validation.cpp): from reaching 95 % of the speed (the thesis run starts at speed, 900 mm
# before the bump) until the rear wheel W6 is 0.9 m past the bump; the thesis does not state where
# its RMS window ends, so its one stated lead (900 mm of flat road before the bump) is used as the
# lead-out too (the same flat road on both sides of the obstacle). `validate` also reports 0.2,
# 0.5 and 2.0 m (window_sensitivity; the RMS of this transient falls ~25 % from 0.5 to 2 m), for
# which the run is 8.5 s long.
duration_s: 8.5
settle_s: 1.0
# Physics step 0.25 ms: where the thesis-comparison figures converge (full validate 2026-12-24,
# --physics-dt: Tables 4.14-4.17 figures within 1.1 % of a 0.1 ms run, the strips within 2 %).
# At the 1 ms default the explicit arms' stability cap on the contact damping (0.4 m/dt of an
# arm) and the arm mode move them by up to +22 % (locked ditch VA), +17 % (locked bump BA) and
# +51 % (strips 0.1 m/s): that is discretisation, not the model (make bench: trade-off table).
physics_dt_s: 0.00025
suspension: unlocked
# The sprocket turns at the scripted speed whatever the load, as in the thesis's ride runs ("an
# imposed angular velocity to the sprocket", section 4.2.5.1, stated for the bump and used for
# every ride scenario); the rover's own motor drive is reported beside it (validate, `drive` 0).
drive: sprocket_speed
start: {x_m: 1.585, y_m: 0.0, yaw_deg: 0.0}
terrain:
  type: bump
  length_m: 10.0
  feature_x_m: 3.0
  height_m: 0.035
  bump_width_m: 0.07
commands:
  t_s: [0.0]
  v_m_s: [0.55]
  accel_limit_m_s2: 1.0
