# polibot-suspension parameters (onboard estimate of both sides' suspension state, 20 Hz).
# The geometry file, gravity and the soil of sinkage_m come from the stack's world description
# (world.yaml, `--world`), shared with polibot-planner and polibot-sim.
period_us: 50000                       # 20 Hz step (CONVENTIONS.md channel table)
pose_timeout_us: 500000                # no pose newer than this: STATUS_NO_INPUT
patch_timeout_us: 2000000              # terrain patch older than this: flat terrain (2 Hz source)
# Terrain profile under each track, thesis frame X (rearward from W3's contact point):
profile_x_min_m: -0.30
profile_x_max_m: 1.00
profile_samples: 66                    # 2 cm spacing
# Where W3's contact point sits ahead of the pose position along the heading (m). The pose is
# the sprocket-line centre (Table 4.11 frame); at the baseline W3 is X_A = 304 mm ahead of it.
w3_ahead_of_pose_m: 0.304
low_tension_threshold_n: 10.0          # detracking risk below this track tension
max_iterations: 30                     # warm-started dogleg iterations per side per step
