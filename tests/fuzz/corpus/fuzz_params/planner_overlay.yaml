base: planner.yaml
replan: {terrain_feedback: false}
map: {max_safe_slope_deg: 18.0}
