# The planner parameters of scenario climb_hidden_sand: the shipped planner.yaml (config folder)
# with this site's prior map and goal. What the planner knows: the DTM (right) and the prior
# material map (wrong about the lane: it says paved, it is sand).
base: planner.yaml
map:
  dtm: maps/climb_dtm.tif
  materials: maps/climb_materials.tif
goal_m: [17.5, 155.0]
# The felt class applies to the prior map's material unit under the rover (the lane is a drawn
# boundary: imagery saw the lane, it named its material wrong), as far as 80 m: the whole lane
# (README "When the map is wrong": with the disk, or a unit radius shorter than the lane, feeling
# the sand does not pay here).
replan:
  terrain_spread_unit: true
  terrain_spread_m: 80.0
