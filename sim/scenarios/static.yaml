# Rest on flat paved ground (Table 4.7).
name: static
seed: 1
duration_s: 4.0
settle_s: 1.0
# Physics step 0.25 ms: where the thesis-comparison figures converge (full validate 2026-12-24,
# --physics-dt: Tables 4.14-4.17 figures within 1.1 % of a 0.1 ms run, the strips within 2 %).
# At the 1 ms default the explicit arms' stability cap on the contact damping (0.4 m/dt of an
# arm) and the arm mode move them by up to +22 % (locked ditch VA), +17 % (locked bump BA) and
# +51 % (strips 0.1 m/s): that is discretisation, not the model (make bench: trade-off table).
physics_dt_s: 0.00025
suspension: unlocked
start: {x_m: 3.000, y_m: 0.0, yaw_deg: 0.0}
terrain:
  type: flat
  length_m: 10.0
