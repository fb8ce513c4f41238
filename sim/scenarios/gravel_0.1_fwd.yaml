# Training-data run: gravel, 0.1 m/s forward (Table 4.1 speeds).
name: gravel_0.1_fwd
seed: 110
duration_s: 31.0
settle_s: 1.0
suspension: unlocked
start: {x_m: 2.000, y_m: 0.0, yaw_deg: 0.0}
terrain:
  type: flat
  length_m: 30.0
  material: 1
commands:
  t_s: [0.0]
  v_m_s: [0.1]
