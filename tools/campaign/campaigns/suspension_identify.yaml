# The suspension identifiability study (make bench: one 150,000-draw run) split into independent
# seeded chunks, one per task: `engine: command` runs a program per run, with {name} replaced by
# the run's parameter values and {run_dir} by its folder; the program writes summary.json there.
name: suspension_identify
engine: command
command: [polibot-suspension-model, identify, --samples, "{samples}", --seed, "{seed}",
          --json, "{run_dir}/summary.json"]
parameters:
  samples: [15000]
seeds: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10]
success_key: null
limits: {time_s: 1800, mem: 2G}
