# The onboard stack of a real rover, for polibot-launch (installed as /etc/polibot/rover_stack.yaml):
#   polibot-launch /etc/polibot/rover_stack.yaml --log-dir /var/log/polibot
# Every process runs on the system clock and reads its params from the config folder
# (/etc/polibot from the Debian package, PREFIX/etc/polibot after `make install`); the one world
# description (gravity, soils, geometry, vehicle) is world.yaml beside this file, passed to every
# process that reads it. The CAN bus is can0 (bring it up first: tools/deploy/README.md).
# POLIBOT_POSE comes from polibot-odometry (encoders + IMU on CAN, slip-aware EKF); it starts after
# the rover has been still for align_s and an initial fix arrived on POLIBOT_POSE_FIX (GNSS, visual
# odometry or the surveyed start; onboard/odometry/README.md). Until POLIBOT_POSE flows, the planner
# sends no drive command and reports STATE_IDLE / REASON_NO_POSE "waiting for POLIBOT_POSE" on
# POLIBOT_PLANNER_STATUS (and "pose is stale" when it stops); the suspension estimator reports
# STATUS_NO_INPUT on POLIBOT_SUSPENSION. Both are visible in lcm-spy (polibot-lcm-spy).
grace_period_s: 3
world: world.yaml
processes:
  - name: proprio
    command: [polibot-proprio, --can, "socketcan:can0", --rt-priority, "60"]
    max_restarts: 10
    log: proprio.log
  - name: odometry
    command: [polibot-odometry, --can, "socketcan:can0", --rt-priority, "58"]
    max_restarts: 10
    log: odometry.log
  - name: suspension
    command: [polibot-suspension, --rt-priority, "50"]
    max_restarts: 10
    log: suspension.log
  - name: planner
    command: [polibot-planner, --can, "socketcan:can0", --rt-priority, "55"]
    max_restarts: 10
    required: true                     # no planner, no drive commands: stop the stack
    log: planner.log
