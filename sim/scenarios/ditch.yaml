# Ditch: depth = W3 radius, 400 mm long (< wheelbase), at 0.1 m/s (Table 4.15).
name: ditch
seed: 1
# Ditch length: Fig. 4.36's dimensions are not in the text, only "depth = radius of the first road
# wheel (65 mm), length shorter than the longitudinal wheelbase" (630 mm W3..W6, section 4.2.3) so
# that the front climbs out while W6 is still on the first edge: 0.4 m (about 2/3 of the wheelbase;
# W3..W5 spacing 0.21 m, so two wheels can be over the ditch at once). The full validation also
# runs 0.3 and 0.5 m (window_sensitivity, ditch_length_m). Window: from speed until W6 is 0.9 m
# past the far edge (the bump's stated 900 mm lead as the lead-out); 0.2 and 0.5 m also
# reported, hence 30 s at 0.1 m/s.
duration_s: 30.0
settle_s: 1.0
# Physics step 0.25 ms: where the thesis-comparison figures converge (full validate 2026-12-24,
# --physics-dt: Tables 4.14-4.17 figures within 1.1 % of a 0.1 ms run, the strips within 2 %).
# At the 1 ms default the explicit arms' stability cap on the contact damping (0.4 m/dt of an
# arm) and the arm mode move them by up to +22 % (locked ditch VA), +17 % (locked bump BA) and
# +51 % (strips 0.1 m/s): that is discretisation, not the model (make bench: trade-off table).
physics_dt_s: 0.00025
suspension: unlocked
# The sprocket turns at the scripted speed whatever the load, as in the thesis's ride runs ("an
# imposed angular velocity to the sprocket", section 4.2.5.1, stated for the bump and used for
# every ride scenario); the rover's own motor drive is reported beside it (validate, `drive` 0).
drive: sprocket_speed
start: {x_m: 1.920, y_m: 0.0, yaw_deg: 0.0}
terrain:
  type: ditch
  length_m: 10.0
  feature_x_m: 3.0
  depth_m: 0.065
  ditch_length_m: 0.4
commands:
  t_s: [0.0]
  v_m_s: [0.1]
