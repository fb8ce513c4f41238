# Stack description for the real rover (polibot-launch). Processes read the CAN bus on can0 and run
# on the system clock; parameter files are installed in /etc/polibot.
grace_period_s: 3
processes:
  - name: proprio
    command: [polibot-proprio, --params, /etc/polibot/proprio.yaml, --can, "socketcan:can0", --rt-priority, "60"]
    max_restarts: 10
    log: proprio.log
  - name: suspension
    command: [polibot-suspension, --params, /etc/polibot/suspension.yaml, --rt-priority, "50"]
    max_restarts: 10
    log: suspension.log
  - name: planner
    command: [polibot-planner, --params, /etc/polibot/planner.yaml, --can, "socketcan:can0", --rt-priority, "55"]
    max_restarts: 10
    log: planner.log
