# Training-data run for the shipped terrain model: paved on an ISO 8608 class C random profile at
# 0.25 m/s — the speeds and roughness the planner drives at on the Mars demo terrain (the thesis
# campaign runs, {paved,gravel,sand}_{0.1,0.15}_{fwd,rev}.yaml, are flat and slow).
name: train_rough_paved_0.25
seed: 321
duration_s: 41.0
settle_s: 1.0
suspension: unlocked
start: {x_m: 2.0, y_m: 0.0, yaw_deg: 0.0}
terrain:
  type: iso8608
  length_m: 24.0
  feature_x_m: 3.0
  iso_class: C
  profile_length_m: 20.0
  n_min_cycles_m: 0.11
  n_max_cycles_m: 10.0
  material: 0
commands:
  t_s: [0.0]
  v_m_s: [0.25]
  accel_limit_m_s2: 1.0
