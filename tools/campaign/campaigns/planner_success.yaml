# Planner success over random maps (make bench): 20 seeded synthetic Mars maps (each with its own
# start and goal 150-250 m apart, the straight line blocked by a crater), one closed-loop lockstep
# run each, until the planner reports GOAL_REACHED / NO_PATH or 900 s of simulated time.
name: planner_success
engine: lockstep
parameters:
  map_seed: {randint: [1, 1000000]}
sample: 20
sample_seed: 2026
seeds: [1]
timeout_sim_s: 900
limits: {time_s: 1800, mem: 3G}
slurm: {retries: 1}
