# Training-data run: sand, 0.15 m/s forward (Table 4.1 speeds).
name: sand_0.15_fwd
seed: 122
duration_s: 31.0
settle_s: 1.0
suspension: unlocked
start: {x_m: 2.000, y_m: 0.0, yaw_deg: 0.0}
terrain:
  type: flat
  length_m: 30.0
  material: 2
commands:
  t_s: [0.0]
  v_m_s: [0.15]
