# The same kind of run on the process stack (tools/demo/make_stack.sh + polibot-launch, each run in
# its own network namespace, simulator paced at 8x real time): not deterministic, see README.
name: stack_smoke
engine: stack
parameters:
  map_seed: [31191]
seeds: [1]
timeout_sim_s: 30
stack: {speed: 8, timeout_wall_s: 120}
limits: {time_s: 300, mem: 2G}
