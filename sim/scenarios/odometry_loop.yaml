# Odometry check: 6 s at rest (the estimator's alignment), then straight runs and on-the-spot /
# arc turns over paved ground, a gravel patch and a sand patch (track slip), 0.3 m/s.
name: odometry_loop
seed: 11
duration_s: 100.0
settle_s: 1.0
suspension: unlocked
start: {x_m: 2.0, y_m: 0.0, yaw_deg: 0.0}
terrain:
  type: flat
  length_m: 40.0
  material: 0
  patches:
    x_min_m: [6.0, 12.0]
    x_max_m: [10.0, 20.0]
    y_min_m: [-10.0, -10.0]
    y_max_m: [10.0, 10.0]
    material: [1, 2]
commands:
  t_s:            [0.0, 6.0, 56.0, 66.0, 76.0, 86.0, 90.0]
  v_m_s:          [0.0, 0.3, 0.0,  0.2,  0.3,  0.0,  0.0]
  yaw_rate_rad_s: [0.0, 0.0, 0.3,  0.1,  0.0,  0.0,  0.0]
