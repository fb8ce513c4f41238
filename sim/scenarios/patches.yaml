# Paved -> gravel -> sand patches along x at 0.1 m/s (material transitions for the classifier).
name: patches
seed: 7
duration_s: 61.0
settle_s: 1.0
suspension: unlocked
start: {x_m: 1.0, y_m: 0.0, yaw_deg: 0.0}
terrain:
  type: flat
  length_m: 10.0
  material: 0
  patches:
    x_min_m: [3.0, 5.0]
    x_max_m: [5.0, 8.0]
    y_min_m: [-3.0, -3.0]
    y_max_m: [3.0, 3.0]
    material: [1, 2]
commands:
  t_s: [0.0]
  v_m_s: [0.1]
