# Ditch: depth = W3 radius, 400 mm long (< wheelbase), at 0.1 m/s (Table 4.15).
name: ditch
seed: 1
duration_s: 25.0
settle_s: 1.0
suspension: unlocked
start: {x_m: 1.920, y_m: 0.0, yaw_deg: 0.0}
terrain:
  type: ditch
  length_m: 10.0
  feature_x_m: 3.0
  depth_m: 0.065
  ditch_length_m: 0.4
commands:
  t_s: [0.0]
  v_m_s: [0.1]
