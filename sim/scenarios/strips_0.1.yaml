# Track of rigid strips (65-125 mm high, 60 mm wide, 100 mm apart) at 0.1 m/s (section 4.2.4.2).
name: strips_0.1
seed: 1
duration_s: 40.0
settle_s: 1.0
# Physics step 0.25 ms: where the thesis-comparison figures converge (full validate 2026-12-24,
# --physics-dt: Tables 4.14-4.17 figures within 1.1 % of a 0.1 ms run, the strips within 2 %).
# At the 1 ms default the explicit arms' stability cap on the contact damping (0.4 m/dt of an
# arm) and the arm mode move them by up to +22 % (locked ditch VA), +17 % (locked bump BA) and
# +51 % (strips 0.1 m/s): that is discretisation, not the model (make bench: trade-off table).
physics_dt_s: 0.00025
suspension: unlocked
# Imposed sprocket speed, as in the thesis's multibody runs (the strips run reproduces the field
# test's measured motor speeds, Fig. 4.24; section 4.2.5.1 states the imposed drive).
drive: sprocket_speed
start: {x_m: 2.420, y_m: 0.0, yaw_deg: 0.0}
terrain:
  type: strips
  length_m: 10.0
  feature_x_m: 3.0
  h_min_m: 0.065
  h_max_m: 0.125
  strip_width_m: 0.06
  gap_m: 0.1
  strip_count: 16
commands:
  t_s: [0.0]
  v_m_s: [0.1]
