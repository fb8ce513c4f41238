# Demo: the synthetic Mars map (DTM + material layer) given by path. With
# generate_mars_if_missing the planner's seeded generator writes the two GeoTIFFs on first use
# (POLIBOT_MAP_DIR, default $TMPDIR/polibot_maps), so planner and simulator load the same files.
# No scripted commands: the onboard planner drives the rover through MOTOR_CMD frames.
name: mars_default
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
