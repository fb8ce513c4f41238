# Training traverses for the terrain model (the Mars part of tools/terrain/make_sim_model.sh):
# the whole closed loop drives maps other than the demo's (map 1), keeping the CAN bus (candump)
# and every LCM message (POLIBOT_SIM_TRUTH = labels) of each run. Then
#   polibot-campaign manifest DIR && polibot-terrain dataset --manifest DIR/manifest.txt --out D.csv
name: terrain_training
engine: lockstep
parameters:
  map_seed: [2, 3, 4, 5, 6, 7]
  planner.drive.max_speed_m_s: [0.25, 0.4]
seeds: [1]
timeout_sim_s: 600
logs: [lcmlog, candump]
limits: {time_s: 1800, mem: 3G}
