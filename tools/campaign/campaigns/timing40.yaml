# Backend timing (tools/campaign/time_backends.sh): 40 random maps, 30 s of simulated time each.
name: timing40
engine: lockstep
parameters:
  map_seed: {randint: [1, 1000000]}
sample: 40
sample_seed: 40
seeds: [1]
timeout_sim_s: 30
limits: {time_s: 600, mem: 2G}
slurm: {retries: 1, poll_s: 2}
