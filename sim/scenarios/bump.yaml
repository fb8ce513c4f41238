# Sinusoidal bump Eq. 4.12 (H 35 mm, W 70 mm) at 0.55 m/s, 900 mm of flat before it (Table 4.14).
name: bump
seed: 1
duration_s: 5.5
settle_s: 1.0
suspension: unlocked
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
