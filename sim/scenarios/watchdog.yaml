# Commands stop after 5 s: the motor-controller watchdog must stop the rover.
name: watchdog
seed: 3
duration_s: 10.0
settle_s: 1.0
suspension: unlocked
start: {x_m: 2.0, y_m: 0.0, yaw_deg: 0.0}
terrain:
  type: flat
  length_m: 10.0
commands:
  t_s: [0.0]
  v_m_s: [0.15]
  end_s: 5.0
