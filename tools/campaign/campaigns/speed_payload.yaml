# A grid: planner top speed x payload on the demo map, two sensor-noise seeds each (12 runs).
name: speed_payload
engine: lockstep
parameters:
  planner.drive.max_speed_m_s: [0.3, 0.4, 0.5]
  payload_kg: [0.0, 20.0]
seeds: [1, 2]
timeout_sim_s: 900
limits: {time_s: 1800, mem: 3G}
