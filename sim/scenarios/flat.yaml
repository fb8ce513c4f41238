# Straight drive at 0.1 m/s on flat paved ground, then stop.
name: flat
seed: 1
duration_s: 21.0
settle_s: 1.0
suspension: unlocked
start: {x_m: 2.000, y_m: 0.0, yaw_deg: 0.0}
terrain:
  type: flat
  length_m: 30.0
commands:
  t_s: [0.0, 18.0]
  v_m_s: [0.1, 0.0]
