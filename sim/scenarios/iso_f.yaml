# ISO 8608 class F random profile (seeded) at 0.5 m/s (Table 4.17).
name: iso_f
seed: 8608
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
