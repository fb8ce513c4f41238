# ISO 8608 class F random profile (seeded) at 0.5 m/s (Table 4.17).
name: iso_f
seed: 8608
# Profile length and window: not stated in the thesis. 12 m of profile (24 s at 0.5 m/s, 1 m fade
# in/out) is long enough that the RMS of a class-F realisation is within a few % of its ensemble
# value for the 0.11..10 cycles/m band; window = the whole run at speed (the thesis shows the
# whole run in Fig. 4.42); the profile-only window is also reported (window_sensitivity).
duration_s: 27.0
settle_s: 1.0
suspension: unlocked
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
