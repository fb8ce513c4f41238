# Turn on the spot at 0.3 rad/s after 6 s at rest (the estimator's alignment), on paved ground: the rover turns; the negative control of turn_in_place_sand.yaml (no
# hazard expected).
name: turn_in_place_paved
seed: 5
duration_s: 30.0
settle_s: 1.0
suspension: unlocked
start: {x_m: 5.0, y_m: 0.0, yaw_deg: 0.0}
terrain:
  type: flat
  length_m: 10.0
  material: 0
commands:
  t_s: [0.0, 6.0, 26.0]
  v_m_s: [0.0, 0.0, 0.0]
  yaw_rate_rad_s: [0.0, 0.3, 0.0]
