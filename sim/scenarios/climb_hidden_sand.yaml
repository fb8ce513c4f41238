# Issue 19, "the map is wrong" where it costs: a sand climb. A 40 m x 170 m site (made by
# scenarios/maps/make_climb_site.py): level ground, an 80 m climb of grade 0.2 (16 m up), a
# plateau with the goal. The planner's prior material map (climb_hidden_sand.planner.yaml: what
# orbital imagery would say) shows a smooth 8 m lane straight up the climb (x 16-24 m) and calls
# it paved, the ground around it gravel; the line start -> goal runs up the lane 1.5 m inside its
# west edge. In the simulator the lane is soft sand (the patch below; material 2, the thesis's
# regolith: k_c 1.4 kN/m^2, k_phi 820 kN/m^3); the gravel around it is what the map says. Nothing
# but the rover's own proprioceptive terrain classes (CAN signals -> polibot-proprio) tells the
# planner. Why a climb: level sand costs this simulator's rover energy but almost no time, a sand
# climb costs both (make_climb_site.py, README "When the map is wrong").
#   make demo SCENARIO=climb_hidden_sand [FEEDBACK=off]
#   tools/campaign/feedback_ab.py --campaign terrain_feedback_climb_ab ...   # the A/B (README)
name: climb_hidden_sand
seed: 42
duration_s: 1800.0
settle_s: 1.0
suspension: unlocked
planner_params: climb_hidden_sand.planner.yaml
start: {x_m: 17.5, y_m: 8.0, yaw_deg: 90.0}
terrain:
  type: dtm
  dtm_file: maps/climb_dtm.tif
  material_file: maps/climb_materials.tif
  # Overrides the material file inside the rectangle (the simulator's truth only): the lane.
  patches:
    x_min_m: [16.0]
    x_max_m: [24.0]
    y_min_m: [28.0]
    y_max_m: [116.0]
    material: [2]
