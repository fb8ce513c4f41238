# The planner parameters of scenario climb_hidden_sand: the shipped planner.yaml (config folder)
# with this site's prior map and goal. What the planner knows: the DTM (right) and the prior
# material map (wrong about the lane: it says paved, it is sand).
base: planner.yaml
map:
  dtm: maps/climb_dtm.tif
  materials: maps/climb_materials.tif
goal_m: [17.5, 155.0]
