# polibot-proprio parameters (read by polibot-proprio and by polibot-terrain dataset, so the
# online and offline features are computed identically).
sample_rate_hz: 100          # signal sampling on the node clock (thesis logs at 100 Hz)
window_s: 2.0                # thesis ws = 2 s (Section 3.1.3.2)
hop_s: 1.0                   # one window report per second (50 % overlap)
sensor_publish_hz: 20        # POLIBOT_SENSORS rate
stale_timeout_s: 0.05        # an input whose newest frame is older than this is stale (5 frames)
node_silent_timeout_s: 0.5   # a CAN node seen before and silent this long: health DEGRADED (STALE_SENSOR)
max_stale_fraction: 0.05     # up to 5 % of a window's samples may hold a stale input (last value)
max_abs_z: 10.0              # standardized feature beyond +-10 sd of training: UNKNOWN (out of range)
model_file: models/terrain_default.pbtm   # beside this file, else in share/polibot; must exist
                                          # (no model_file key: windows are UNKNOWN)
require_model: false
filter:                      # temporal filter over window decisions (HMM, terrain_filter.hpp)
  switch_probability: 0.05   # p: prior probability that the terrain changes between two hops
  hit_probability: 0.8       # a: probability that one raw window decision is right
vehicle:
  sprocket_radius_m: 0.1     # R_N: sprocket pitch diameter 200 mm (CONVENTIONS.md, thesis Table 4.6)
  gear_ratio: 30             # tau: motor speed = 30 x sprocket speed
  # 350 W / 24 V brushed DC motor: rated ~17 A at ~1.1 N*m -> ~0.065 N*m/A. ASSUMED (no datasheet in
  # the thesis); k_T = 0.065 * 30 * 0.9 = 1.76 N*m/A at the sprocket (Eq. 3.15).
  motor_torque_constant_nm_per_a: 0.065
  gearbox_efficiency: 0.9    # ASSUMED
  motor_efficiency: 0.85     # eta, Eq. 3.10 (thesis value)
  # k_z of Eq. 3.12: the rubber track on a road wheel is far stiffer than SherpaTT's flexible
  # wheel (69 N/mm); ASSUMED 1000 N/mm, so R stays within 0.3 % of R_N at 300 N.
  track_vertical_stiffness_n_per_mm: 1000
  fz_min_n: 5.0              # |F_z| below 5 N: wheel unloaded, ratio signals meaningless
  min_speed_m_s: 0.005       # mean sprocket speed below 5 mm/s: not moving
