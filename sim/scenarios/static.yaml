# Rest on flat paved ground (Table 4.7).
name: static
seed: 1
duration_s: 4.0
settle_s: 1.0
suspension: unlocked
start: {x_m: 3.000, y_m: 0.0, yaw_deg: 0.0}
terrain:
  type: flat
  length_m: 10.0
