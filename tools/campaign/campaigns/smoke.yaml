# A few short lockstep runs (make test): two random maps x one seed, 15 s of simulated time each.
name: smoke
engine: lockstep
parameters:
  map_seed: {randint: [1, 100000]}
sample: 2
sample_seed: 3
seeds: [1]
timeout_sim_s: 15
limits: {time_s: 300, mem: 2G}
