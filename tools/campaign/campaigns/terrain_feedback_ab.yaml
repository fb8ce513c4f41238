# Issue 19 A/B: the map is wrong (mars_hidden_sand: sand the prior map calls bedrock/gravel across
# the best prior path), terrain feedback on vs off, same scenario seeds. Energy needs the candumps.
# One command for the table: tools/campaign/feedback_ab.py --build-dir build --out DIR
name: terrain_feedback_ab
engine: lockstep
files:
  scenario: scenarios/mars_hidden_sand.yaml
parameters:
  planner.replan.terrain_feedback: [true, false]
seeds: [1, 2, 3, 4]
timeout_sim_s: 1200
limits: {time_s: 2400, mem: 3G}
logs: [candump]
success_key: goal_reached
