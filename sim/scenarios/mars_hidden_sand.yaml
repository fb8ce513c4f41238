# Issue 19, "the map is wrong": the demo's synthetic Mars map (mars_seed 1, the planner's embedded
# map; its material layer is what orbital imagery would say), but in the simulator a 20 m x 56 m
# stretch of soft sand (material 2, the thesis's regolith: k_c 1.4 kN/m^2, k_phi 820 kN/m^3) lies
# across the best prior path east of the big crater, where the prior material map says bedrock and
# gravel. Nothing but the rover's own proprioceptive terrain classes (CAN signals -> polibot-proprio)
# tells the planner: the perceived terrain patch carries heights only. Seeded like mars_default.
#   make demo SCENARIO=mars_hidden_sand [FEEDBACK=off]
#   tools/campaign/feedback_ab.sh build OUT        # the A/B over several seeds (README)
name: mars_hidden_sand
seed: 42
duration_s: 3600.0
settle_s: 1.0
suspension: unlocked
start: {from_terrain: true}
terrain:
  type: dtm
  dtm_file: ${POLIBOT_MAP_DIR}/mars_default_dtm.tif
  material_file: ${POLIBOT_MAP_DIR}/mars_default_materials.tif
  generate_mars_if_missing: true
  mars_seed: 1
  # Overrides the material file inside the rectangle (the simulator's truth only).
  patches:
    x_min_m: [158.0]
    x_max_m: [178.0]
    y_min_m: [52.0]
    y_max_m: [108.0]
    material: [2]
