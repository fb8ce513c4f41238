# ISO 8608 class F random profile (seeded) at 0.5 m/s (Table 4.17).
name: iso_f
seed: 8608
# Profile length and window: not stated in the thesis. 12 m of profile (24 s at 0.5 m/s, 1 m fade
# in/out); window = the whole run at speed (the thesis shows the whole run in Fig. 4.42); the
# profile-only window is also reported (window_sensitivity). 12 m is NOT long enough for the
# profile's RMS to be near its ensemble value: the band starts at 0.11 cycles/m (9 m waves), and
# the next two seeds give a profile RMS of 39.1 and 59.3 mm (this one 43.9 mm).
# Band and realisation: not stated either (the thesis gives the class and the profile's RMS,
# 0.0383 m, §4.2.4). n_max 10 cycles/m (a 0.1 m wavelength) is used; the full validation also
# runs n_max 5 and 20 and the next two seeds (window_sensitivity). Measured 2026-12-23, VA rms
# unlocked / locked: 1.35 / 1.49 (n_max 5), 1.69 / 2.20 (10, this file), 2.10 / 3.18 (20: both
# within ±35 % of 2.61 / 3.75); seeds 8609 and 8610: 1.71 / 2.43 and 1.79 / 2.52. So the ISO F
# miss is as much the undocumented band as the model.
duration_s: 27.0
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
start: {x_m: 2.420, y_m: 0.0, yaw_deg: 0.0}
terrain:
  type: iso8608
  length_m: 20.0
  feature_x_m: 3.0
  iso_class: F
  profile_length_m: 12.0
  n_min_cycles_m: 0.11
  n_max_cycles_m: 10.0
commands:
  t_s: [0.0]
  v_m_s: [0.5]
  accel_limit_m_s2: 1.0
