# The onboard stack of a real rover, for polibot-launch (installed as /etc/polibot/rover_stack.yaml):
#   polibot-launch /etc/polibot/rover_stack.yaml --log-dir /var/log/polibot
# Every process runs on the system clock and reads its params from the config folder
# (/etc/polibot from the Debian package, PREFIX/etc/polibot after `make install`); the one world
# description (gravity, soils, geometry, vehicle) is world.yaml beside this file, passed to every
# process that reads it. The CAN bus is can0 (bring it up first: tools/deploy/README.md).
# From outside the stack: POLIBOT_POSE (a localization source). Until one publishes, the planner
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
  - name: suspension
    command: [polibot-suspension, --rt-priority, "50"]
    max_restarts: 10
    log: suspension.log
  - name: planner
    command: [polibot-planner, --can, "socketcan:can0", --rt-priority, "55"]
    max_restarts: 10
    log: planner.log
