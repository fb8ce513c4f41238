#pragma once
// polibot-odometry as a core::Node: motor-controller STATUS1 frames (encoder counts, motor speed)
// and IMU frames from CAN, optional absolute fixes on POLIBOT_POSE_FIX (pose_fix_t) ->
// StaticAligner (start-up: gyro bias, roll, pitch) -> SlipEkf at 100 Hz -> POLIBOT_POSE (pose_t)
// and POLIBOT_ODOMETRY (odometry_state_t) at state_publish_hz, hazard flag from
// ImmobilizationMonitor. Zero heap allocations after construction (on_can, on_lcm, step).
// Parameters: params/odometry.yaml (read_odometry_params). Health reasons are named counters
// (counters()).
//
// Start-up: the node publishes POLIBOT_ODOMETRY with STATUS_INITIALIZING (and no POLIBOT_POSE)
// until (a) the tracks have been at rest for align_s and (b) an initial pose is known (from the
// parameters, or the first fix on POLIBOT_POSE_FIX when initial_pose.source is "fix").
// Stale sensors: encoder or IMU older than stale_timeout_s -> that update is skipped and counted,
// status DEGRADED with the reason. Divergence: repeated numerical failures or a position sigma
// above the limit -> re-initialised at the last good estimate with the initial uncertainty.
#include <polibot/odometry_state_t.hpp>
#include <polibot/pose_fix_t.hpp>
#include <polibot/pose_t.hpp>
#include <string>

#include "polibot/can/polibot_codec.hpp"
#include "polibot/core/node.hpp"
#include "polibot/core/params.hpp"
#include "polibot/msgs/channels.hpp"
#include "polibot/odometry/kinematics.hpp"
#include "polibot/odometry/monitors.hpp"
#include "polibot/odometry/slip_ekf.hpp"

namespace polibot::odometry {

struct OdometryConfig {
  FilterConfig filter;
  HazardConfig hazard;
  double rate_hz = 100;
  int publish_every_steps = 2;         // POLIBOT_POSE every this many filter steps
  int state_publish_every_steps = 10;  // POLIBOT_ODOMETRY every this many filter steps
  int64_t stale_us = 100000;
  double align_s = 5.0;
  double align_max_speed_m_s = 0.05;      // alignment: tracks slower than this ...
  double align_max_rate_rad_s = 0.02;     // ... and no rotation (raw gyro below this)
  double stationary_speed_m_s = 0.002;    // |track speed| below this on both tracks = at rest
  double zupt_max_rate_rad_s = 0.03;      // ... and |gyro| below this
  double steady_track_accel_m_s2 = 0.05;  // tracks steadier than this (and |r| below the next)
  double steady_yaw_rate_rad_s = 0.1;     // ... make the accelerometer a tilt reference
  bool initial_pose_from_fix = true;
  // A first fix without yaw (a GNSS position): false waits for a fix with yaw (status
  // INITIALIZING with the reason), true takes initial.yaw_rad / yaw_std_rad for the heading.
  bool initial_yaw_from_params = false;
  InitialState initial;    // pose part used when !initial_pose_from_fix
  bool fuse_fixes = true;  // false: a fix only initialises (dead reckoning after)
  int64_t fix_max_age_us = 1000000;
  double max_position_std_m = 100.0;
  int max_consecutive_failures = 20;
};

OdometryConfig read_odometry_params(core::ParamReader& params);  // calls finish()
OdometryConfig load_odometry_params(const std::string& path);

class OdometryNode final : public core::Node {
 public:
  explicit OdometryNode(const OdometryConfig& config);
  const char* name() const override { return "odometry"; }
  int64_t period_us() const override { return period_us_; }
  std::vector<std::string> lcm_channels() const override { return {msgs::kPoseFix}; }
  std::vector<std::string> published_channels() const override {
    return {msgs::kPose, msgs::kOdometry};
  }
  bool wants_can() const override { return true; }
  void on_can(const can::CanFrame& frame) override;
  void on_lcm(const char* channel, const uint8_t* data, int size, int64_t utime) override;
  void step(int64_t now_us, core::NodeOutputs& out) override;
  int counters(core::Counter* out, int max) const override;
  // "STALE_SENSOR: ..." (the status detail) while the filter runs on stale encoder or IMU frames
  // (counted per sensor: stale_encoder_steps, stale_imu_steps), else nullptr.
  const char* health_problem() const override;

  const SlipEkf& filter() const { return ekf_; }
  const ImmobilizationMonitor& hazard() const { return hazard_; }
  const odometry_state_t& last_state() const { return state_msg_; }
  const PlanarPose& encoder_pose() const { return enc_pose_; }
  const PlanarPose& encoder_gyro_pose() const { return enc_gyro_pose_; }

 private:
  // Track surface speed u = R w / tau from the encoder counts over the last kSpeedFrames frames
  // (exact counts; MotorSpeed is noisier, and noise in u biases the slip upwards: u enters the
  // measurement Jacobian, an errors-in-variables bias towards S = 1).
  static constexpr int kSpeedFrames = 5;
  struct Track {
    int32_t count = 0, count_used = 0;
    double speed_m_s = 0;
    double speed_lp_m_s = 0;  // low-passed (0.3 s), for the slip Jacobian
    int64_t time_us = -1;
    bool fresh = false;  // a frame arrived since the last step
    int32_t ring_count[kSpeedFrames + 1] = {};
    int64_t ring_time[kSpeedFrames + 1] = {};
    int ring_head = 0, ring_fill = 0;
  };
  void initialize_filter(int64_t now_us);
  bool encoders_fresh(int64_t now_us) const;
  void align_step(int64_t now_us, bool enc_ok, bool imu_ok);
  void run_filter(int64_t now_us, double dt_s);
  void update_tracks(double dt_s, const double* gyro, bool enc_ok, bool imu_ok, bool& failed);
  void update_tilt(int64_t now_us, double dt_s, const double* gyro, bool imu_ok, bool& failed);
  void update_pending_fix(int64_t now_us, bool& failed);
  void update_status(bool enc_ok, bool imu_ok);
  void integrate_baselines(double dt_s);
  void check_divergence(int64_t now_us);
  bool due(int64_t prev_us, int64_t now_us, int every_steps) const;
  void publish_state(int64_t now_us, core::NodeOutputs& out);  // POLIBOT_ODOMETRY
  void publish_pose(int64_t now_us, core::NodeOutputs& out);   // POLIBOT_POSE (once initialised)
  void set_status(int8_t status, const char* detail);

  OdometryConfig config_;
  int64_t period_us_;
  can::Decoder decoder_;
  can::DecodedFrame decoded_{};
  Track track_[2];
  double gyro_[3] = {}, accel_[3] = {};
  int64_t gyro_time_us_ = -1, accel_time_us_ = -1;
  bool gyro_fresh_ = false, accel_fresh_ = false;
  pose_fix_t fix_msg_;
  PoseFix pending_fix_;
  int64_t pending_fix_utime_ = -1;
  bool have_fix_ = false, fix_pending_ = false;
  StaticAligner aligner_;
  SlipEkf ekf_;
  ImmobilizationMonitor hazard_;
  StateVector last_good_x_ = StateVector::Zero();
  double static_gyro_bias_[3] = {};
  PlanarPose enc_pose_, enc_gyro_pose_;
  double distance_m_ = 0;
  static constexpr int kURing = 50;  // 0.5 s of mean track speed at 100 Hz
  double u_ring_[kURing] = {};
  int u_ring_head_ = 0, u_ring_fill_ = 0;
  double track_accel_ = 0;
  int64_t last_step_us_ = -1;
  int64_t steps_ = 0;
  int consecutive_failures_ = 0;
  int8_t status_ = odometry_state_t::STATUS_INITIALIZING;
  bool stale_problem_ = false;
  mutable char problem_[96] = {};
  pose_t pose_msg_;
  odometry_state_t state_msg_;
  // counters (health reasons)
  int64_t frames_ok_ = 0, frames_rejected_ = 0, fixes_received_ = 0, fixes_bad_ = 0;
  int64_t fixes_ignored_ = 0, fixes_stale_ = 0, stale_encoder_steps_ = 0, stale_imu_steps_ = 0,
          reinits_ = 0;
  int64_t large_uncertainty_steps_ = 0, nan_outputs_suppressed_ = 0;
};

}  // namespace polibot::odometry
