# The simulator with the belt as a taut string on both lock states (issue 15): an overlay of the
# shipped parameters, `polibot-sim ... --params polibot_sim_taut_belt.yaml` (or --sim-params for
# polibot-closedloop / polibot-campaign). The capped spans (span_modulus_max_n_m2) and the 0.6
# corner ramps of the default are DESIGN stand-ins for the belt; here the tensioned steel-cord
# loop itself carries every corner (vehicle.cpp span_taut), with no ramps.
# Measured 2026-12-24 (polibot-sim validate, full, imposed drive, the ride scenarios at their
# converged 0.25 ms step; sim/README.md "At the converged step"): 9 of 16 ride RMS figures within
# +-35 % of Tables 4.14-4.17, unlocked / locked ratios 0.83, 1.30, 0.51, 0.71 (thesis 0.51, 0.70,
# 0.68, 0.70: the ditch not lowered), the static pose 1.99 % off Table 4.7; the default 6 of 16,
# ratios 0.55, 2.72, 0.78, 0.74, 1.87 %. (At 1 ms: 8 of 16, ratios 0.52, 0.97, 0.46, 0.62; the
# ditch's ratio below 1 was the step's.)
# Not the default: on the demo map (polibot-closedloop, lockstep, mars_default) it raises the
# truth's mean track slip from 0.122 to 0.156 and lowers the terrain classifier's accuracy from
# 0.949 to 0.885 (the shipped simulator model and the odometry were fitted on the default's
# physics); it costs the unlocked bump's pitch (2x the thesis) and the locked step (2.3x).
base: polibot_sim.yaml
vehicle:
  span_taut_string: true
  belt_envelope_slope: 0.0
  # Calibrated to Table 4.7 for this belt (tools/sim_calibration/calibrate_pretension.sh, 10 N
  # grid 630-700: 1.96 % at 690 N; 720 N gives 2.76 %; at the ride scenarios' 0.25 ms step
  # 1.99 % at 690 N, 1.96 % at 680 N on a 20 N grid: kept, the 40 N grid's pick at either step).
  belt_pretension_n: 690.0
