# Issue 19 A/B where avoiding pays: climb_hidden_sand (a sand lane up an 80 m climb of grade 0.2
# that the prior map calls paved; the scenario brings its own map and goal, planner_params),
# terrain feedback on vs off, same scenario seeds. Energy needs the candumps.
# One command for the table: tools/campaign/feedback_ab.py --campaign terrain_feedback_climb_ab ...
name: terrain_feedback_climb_ab
engine: lockstep
files:
  scenario: scenarios/climb_hidden_sand.yaml
parameters:
  planner.replan.terrain_feedback: [true, false]
seeds: [1, 2, 3, 4, 5, 6]
timeout_sim_s: 1200
limits: {time_s: 2400, mem: 3G}
logs: [candump]
success_key: goal_reached
