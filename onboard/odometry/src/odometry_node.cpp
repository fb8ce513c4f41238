#include "polibot/odometry/odometry_node.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "polibot/msgs/channels.hpp"

namespace polibot::odometry {
namespace {
constexpr const char* kChFix = msgs::kPoseFix;

FilterConfig read_filter(core::ParamReader f, const TrackGeometry& geometry) {
  FilterConfig c;
  c.geometry = geometry;
  c.gravity_m_s2 = f.get_double("gravity_m_s2", 1.0, 30.0);
  c.gyro_noise_density = f.get_double("gyro_noise_density", 1e-7, 1.0);
  c.gyro_bias_walk = f.get_double("gyro_bias_walk", 0.0, 1.0);
  c.accel_bias_walk = f.get_double("accel_bias_walk", 0.0, 10.0);
  c.jerk_density = f.get_double("jerk_density", 1e-4, 100.0);
  c.accel_time_constant_s = f.get_double("accel_time_constant_s", 0.01, 100.0);
  c.speed_density = f.get_double("speed_density", 1e-6, 10.0);
  c.slip_walk = f.get_double("slip_walk", 1e-6, 10.0);
  c.slip_min_speed_m_s = f.get_double("slip_min_speed_m_s", 0.0, 10.0);
  c.slip_time_constant_s = f.get_double("slip_time_constant_s", 0.0, 1e6);
  c.lateral_fraction = f.get_double("lateral_fraction", 0.0, 10.0);
  c.position_floor_density = f.get_double("position_floor_density", 1e-7, 10.0);
  c.track_speed_noise_m_s = f.get_double("track_speed_noise_m_s", 1e-6, 10.0);
  c.kinematic_noise_m_s = f.get_double("kinematic_noise_m_s", 1e-6, 10.0);
  c.common_slip_noise_m_s = f.get_double("common_slip_noise_m_s", 0.0, 10.0);
  c.common_slip_min_yaw_rate_rad_s = f.get_double("common_slip_min_yaw_rate_rad_s", 0.0, 10.0);
  c.gyro_noise_rad_s = f.get_double("gyro_noise_rad_s", 1e-7, 1.0);
  c.accel_noise_m_s2 = f.get_double("accel_noise_m_s2", 1e-4, 100.0);
  c.hard_accel_threshold_m_s2 = f.get_double("hard_accel_threshold_m_s2", 0.01, 100.0);
  c.zupt_speed_noise_m_s = f.get_double("zupt_speed_noise_m_s", 1e-6, 1.0);
  c.gate_tracks = f.get_double("gate_tracks", 1.0, 1e6);
  c.gate_accel = f.get_double("gate_accel", 1.0, 1e6);
  c.gate_fix2 = f.get_double("gate_fix_2dof", 1.0, 1e6);
  c.gate_fix3 = f.get_double("gate_fix_3dof", 1.0, 1e6);
  c.slip_min = f.get_double("slip_min", -10.0, 0.0);
  c.slip_max = f.get_double("slip_max", 0.5, 1.0);
  f.finish();
  return c;
}
}  // namespace

OdometryConfig read_odometry_params(core::ParamReader& p) {
  OdometryConfig c;
  c.rate_hz = p.get_double("rate_hz", 10, 1000);
  const double publish_hz = p.get_double("publish_hz", 1, c.rate_hz);
  c.publish_every_steps = std::max(1, static_cast<int>(std::lround(c.rate_hz / publish_hz)));
  const double state_hz = p.get_double("state_publish_hz", 0.1, c.rate_hz);
  c.state_publish_every_steps = std::max(1, static_cast<int>(std::lround(c.rate_hz / state_hz)));
  c.stale_us = static_cast<int64_t>(std::llround(p.get_double("stale_timeout_s", 0.005, 10) * 1e6));
  c.align_s = p.get_double("align_s", 0.0, 600.0);
  c.stationary_speed_m_s = p.get_double("stationary_speed_m_s", 0.0, 1.0);
  c.align_max_speed_m_s = p.get_double("align_max_speed_m_s", 0.0, 1.0);
  c.align_max_rate_rad_s = p.get_double("align_max_rate_rad_s", 0.0, 1.0);
  c.zupt_max_rate_rad_s = p.get_double("zupt_max_rate_rad_s", 0.0, 1.0);
  c.steady_track_accel_m_s2 = p.get_double("steady_track_accel_m_s2", 0.0, 10.0);
  c.steady_yaw_rate_rad_s = p.get_double("steady_yaw_rate_rad_s", 0.0, 10.0);
  c.fuse_fixes = p.get_bool("fuse_fixes");
  c.fix_max_age_us =
      static_cast<int64_t>(std::llround(p.get_double("fix_max_age_s", 0.001, 60) * 1e6));
  c.max_position_std_m = p.get_double("max_position_std_m", 0.1, 1e6);
  c.max_consecutive_failures = static_cast<int>(p.get_int("max_consecutive_failures", 1, 100000));
  TrackGeometry g;
  {
    core::ParamReader v = p.child("vehicle");
    g.sprocket_radius_m = v.get_double("sprocket_radius_m", 0.01, 1.0);
    g.gear_ratio = v.get_double("gear_ratio", 1, 1000);
    g.encoder_counts_per_rev = v.get_double("encoder_counts_per_rev", 1, 1e7);
    g.track_gauge_m = v.get_double("track_gauge_m", 0.05, 5.0);
    v.finish();
  }
  {
    core::ParamReader i = p.child("initial_pose");
    c.initial_pose_from_fix = i.get_enum("source", {"fix", "params"}) == "fix";
    c.initial_yaw_from_params = i.get_enum("yaw_when_fix_has_none", {"wait", "params"}) == "params";
    InitialState& s = c.initial;
    s.x_m = i.get_double("x_m", -1e7, 1e7);
    s.y_m = i.get_double("y_m", -1e7, 1e7);
    s.yaw_rad = i.get_double("yaw_rad", -10, 10);
    s.position_std_m = i.get_double("position_std_m", 1e-4, 1e4);
    s.yaw_std_rad = i.get_double("yaw_std_rad", 1e-5, 10);
    s.attitude_std_rad = i.get_double("attitude_std_rad", 1e-5, 1);
    s.gyro_bias_std_rad_s = i.get_double("gyro_bias_std_rad_s", 1e-7, 1);
    s.accel_bias_std_m_s2 = i.get_double("accel_bias_std_m_s2", 1e-5, 10);
    s.slip_std = i.get_double("slip_std", 1e-4, 2);
    i.finish();
  }
  c.filter = read_filter(p.child("filter"), g);
  {
    core::ParamReader h = p.child("hazard");
    c.hazard.slip_level = h.get_double("slip_level", 0.05, 1.0);
    c.hazard.hold_s = h.get_double("hold_s", 0.0, 600.0);
    c.hazard.clear_level = h.get_double("clear_level", 0.0, c.hazard.slip_level);
    c.hazard.min_track_speed_m_s = h.get_double("min_track_speed_m_s", 0.0, 10.0);
    h.finish();
  }
  p.finish();
  return c;
}

OdometryConfig load_odometry_params(const std::string& path) {
  core::ParamReader r = core::ParamReader::from_file(path);
  return read_odometry_params(r);
}

OdometryNode::OdometryNode(const OdometryConfig& config)
    : config_(config),
      period_us_(static_cast<int64_t>(std::llround(1e6 / config.rate_hz))),
      aligner_(config.align_s),
      ekf_(config.filter),
      hazard_(config.hazard) {
  state_msg_.detail.reserve(128);
  set_status(odometry_state_t::STATUS_INITIALIZING, "aligning: waiting for sensors");
}

void OdometryNode::on_can(const can::CanFrame& frame) {
  if (decoder_.decode(frame, decoded_) != can::Reject::None) {
    ++frames_rejected_;
    return;
  }
  ++frames_ok_;
  const can::DecodedFrame& d = decoded_;
  switch (d.kind) {
    case can::FrameKind::MotorStatus1: {
      Track& t = track_[d.status1.side == can::Side::Left ? 0 : 1];
      t.count = d.status1.encoder_count;
      if (t.time_us < 0) t.count_used = t.count;  // first frame: no displacement yet
      const int n = kSpeedFrames + 1;
      t.ring_count[t.ring_head] = t.count;
      t.ring_time[t.ring_head] = frame.timestamp_us;
      const int oldest = t.ring_fill < n ? 0 : (t.ring_head + 1) % n;
      t.ring_head = (t.ring_head + 1) % n;
      if (t.ring_fill < n) ++t.ring_fill;
      const int64_t span = frame.timestamp_us - t.ring_time[oldest];
      if (t.ring_fill > 1 && span > 0) {
        t.speed_m_s = track_displacement_m(config_.filter.geometry, t.count, t.ring_count[oldest]) /
                      (static_cast<double>(span) * 1e-6);
      } else {
        // MotorSpeed is motor-shaft rad/s: track surface speed = w / tau * R.
        t.speed_m_s = d.status1.motor_speed_rad_s / config_.filter.geometry.gear_ratio *
                      config_.filter.geometry.sprocket_radius_m;
      }
      t.time_us = frame.timestamp_us;
      t.fresh = true;
      break;
    }
    case can::FrameKind::ImuGyro:
      for (int a = 0; a < 3; ++a) gyro_[a] = d.gyro.gyro_rad_s[a];
      gyro_time_us_ = frame.timestamp_us;
      gyro_fresh_ = true;
      break;
    case can::FrameKind::ImuAccel:
      for (int a = 0; a < 3; ++a) accel_[a] = d.accel.accel_m_s2[a];
      accel_time_us_ = frame.timestamp_us;
      accel_fresh_ = true;
      break;
    default:
      break;  // status2/3, load cell, commands, heartbeats: not used by the estimator
  }
}

void OdometryNode::on_lcm(const char* channel, const uint8_t* data, int size, int64_t utime) {
  if (std::strcmp(channel, kChFix) != 0) return;
  ++fixes_received_;
  if (fix_msg_.decode(data, 0, size) != size) {
    ++fixes_bad_;
    return;
  }
  PoseFix& f = pending_fix_;
  f.x_m = fix_msg_.position_m[0];
  f.y_m = fix_msg_.position_m[1];
  f.yaw_rad = fix_msg_.yaw_rad;
  f.has_yaw = fix_msg_.has_yaw != 0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) f.covariance[i][j] = fix_msg_.covariance[i][j];
  pending_fix_utime_ = fix_msg_.utime > 0 ? fix_msg_.utime : utime;
  fix_pending_ = true;
}

bool OdometryNode::encoders_fresh(int64_t now_us) const {
  return track_[0].time_us >= 0 && track_[1].time_us >= 0 &&
         now_us - std::min(track_[0].time_us, track_[1].time_us) <= config_.stale_us;
}

void OdometryNode::step(int64_t now_us, core::NodeOutputs& out) {
  const int64_t prev_us = last_step_us_;
  const double dt = last_step_us_ < 0 ? 0.0 : static_cast<double>(now_us - last_step_us_) * 1e-6;
  last_step_us_ = now_us;
  const bool enc_ok = encoders_fresh(now_us);
  const bool imu_ok = gyro_time_us_ >= 0 && accel_time_us_ >= 0 &&
                      now_us - std::min(gyro_time_us_, accel_time_us_) <= config_.stale_us;
  if (!enc_ok) ++stale_encoder_steps_;
  if (!imu_ok) ++stale_imu_steps_;
  if (!ekf_.initialized()) {
    align_step(now_us, enc_ok, imu_ok);
  } else if (dt > 0.0) {
    run_filter(now_us, dt);
  }
  for (Track& t : track_) {
    if (t.fresh) t.count_used = t.count;
    t.fresh = false;
  }
  gyro_fresh_ = accel_fresh_ = false;
  if (due(prev_us, now_us, config_.state_publish_every_steps)) publish_state(now_us, out);
  if (due(prev_us, now_us, config_.publish_every_steps)) publish_pose(now_us, out);
  ++steps_;
}

// Publishing instants are the multiples of the period on the node's clock, not every n-th step
// from whenever the node started: messages then share time stamps with other sources sampled on
// the same clock (the simulator's truth at 20 Hz matches every POLIBOT_ODOMETRY at 10 Hz).
bool OdometryNode::due(int64_t prev_us, int64_t now_us, int every_steps) const {
  if (prev_us < 0) return true;
  const int64_t period = std::max<int64_t>(1, std::llround(1e6 * every_steps / config_.rate_hz));
  return now_us / period != prev_us / period;
}

void OdometryNode::align_step(int64_t now_us, bool enc_ok, bool imu_ok) {
  stale_problem_ = false;
  // Alignment needs no rotation and slow tracks, not a perfect standstill: a rover whose motors
  // are off until the stack has a pose may creep down a slope (seen in the simulator, ~2 cm/s);
  // the gyro still reads its bias and the slow slide barely tilts the specific force.
  const bool slow = enc_ok && std::abs(track_[0].speed_m_s) <= config_.align_max_speed_m_s &&
                    std::abs(track_[1].speed_m_s) <= config_.align_max_speed_m_s &&
                    std::abs(gyro_[0]) < config_.align_max_rate_rad_s &&
                    std::abs(gyro_[1]) < config_.align_max_rate_rad_s &&
                    std::abs(gyro_[2]) < config_.align_max_rate_rad_s;
  if (enc_ok && imu_ok && gyro_fresh_) aligner_.add(now_us, slow, gyro_, accel_);
  // A heading guessed silently would be a wrong pose published with confidence: wait for it.
  const bool fix_lacks_yaw = config_.initial_pose_from_fix && !have_fix_ && fix_pending_ &&
                             !pending_fix_.has_yaw && !config_.initial_yaw_from_params;
  if (aligner_.aligned() && fix_lacks_yaw) {
    set_status(odometry_state_t::STATUS_INITIALIZING,
               "aligned: the initial fix has no yaw; waiting for a POLIBOT_POSE_FIX with yaw "
               "(initial_pose.yaw_when_fix_has_none: params takes yaw_rad)");
  } else if (aligner_.aligned() && (!config_.initial_pose_from_fix || have_fix_ || fix_pending_)) {
    initialize_filter(now_us);
  } else if (!enc_ok || !imu_ok) {
    set_status(odometry_state_t::STATUS_INITIALIZING,
               !imu_ok ? "aligning: waiting for IMU frames" : "aligning: waiting for encoders");
  } else if (!aligner_.aligned()) {
    set_status(odometry_state_t::STATUS_INITIALIZING, "aligning: keep the rover still");
  } else {
    set_status(odometry_state_t::STATUS_INITIALIZING,
               "aligned: waiting for an initial fix on POLIBOT_POSE_FIX");
  }
}

const char* OdometryNode::health_problem() const {
  if (!stale_problem_ || status_ == odometry_state_t::STATUS_DIVERGED) return nullptr;
  std::snprintf(problem_, sizeof problem_, "STALE_SENSOR: %s", state_msg_.detail.c_str());
  return problem_;
}

void OdometryNode::initialize_filter(int64_t now_us) {
  InitialState s = config_.initial;
  aligner_.result(s.gyro_bias_rad_s, s.roll_rad, s.pitch_rad);
  for (int i = 0; i < 3; ++i) static_gyro_bias_[i] = s.gyro_bias_rad_s[i];
  if (config_.initial_pose_from_fix && fix_pending_) {
    s.x_m = pending_fix_.x_m;
    s.y_m = pending_fix_.y_m;
    s.position_std_m = std::sqrt(
        std::max(1e-8, 0.5 * (pending_fix_.covariance[0][0] + pending_fix_.covariance[1][1])));
    if (pending_fix_.has_yaw) {
      s.yaw_rad = pending_fix_.yaw_rad;
      s.yaw_std_rad = std::sqrt(std::max(1e-10, pending_fix_.covariance[2][2]));
    }
    fix_pending_ = false;
    have_fix_ = true;
  }
  ekf_.initialize(s);
  if (!ekf_.initialized()) {
    set_status(odometry_state_t::STATUS_DIVERGED, "initial state not finite: check the fix");
    aligner_.reset();
    return;
  }
  last_good_x_ = ekf_.state();
  enc_pose_ = {s.x_m, s.y_m, wrap_angle(s.yaw_rad)};
  enc_gyro_pose_ = enc_pose_;
  (void)now_us;
  set_status(odometry_state_t::STATUS_OK, "tracking");
}

void OdometryNode::run_filter(int64_t now_us, double dt) {
  const bool imu_ok = gyro_time_us_ >= 0 && now_us - gyro_time_us_ <= config_.stale_us;
  // A stale gyro: propagate with the bias only (zero rate) and say so.
  const double* g = gyro_;
  const double zero_rate[3] = {ekf_.state()[kBgx], ekf_.state()[kBgy], ekf_.state()[kBgz]};
  if (!imu_ok) g = zero_rate;
  const bool enc_ok = encoders_fresh(now_us);
  // After a numerical failure the later updates of this step are skipped (failed short-circuits).
  bool failed = ekf_.predict(dt, g) == UpdateResult::Numerical;
  update_tracks(dt, g, enc_ok, imu_ok, failed);
  update_tilt(now_us, dt, g, imu_ok, failed);
  update_pending_fix(now_us, failed);
  integrate_baselines(dt);
  const double slip[2] = {ekf_.state()[kSlipL], ekf_.state()[kSlipR]};
  const double u[2] = {track_[0].speed_m_s, track_[1].speed_m_s};
  hazard_.update(now_us, slip, u);
  consecutive_failures_ = failed ? consecutive_failures_ + 1 : 0;
  check_divergence(now_us);
  if (status_ == odometry_state_t::STATUS_DIVERGED) return;
  update_status(enc_ok, imu_ok);
}

// Track speeds (low-passed too) and, at rest with a still gyro, a zero-velocity update. failed:
// set on a numerical failure; when already set, the filter updates are skipped.
void OdometryNode::update_tracks(double dt, const double* g, bool enc_ok, bool imu_ok,
                                 bool& failed) {
  for (Track& t : track_)
    t.speed_lp_m_s += std::min(1.0, dt / 0.3) * (t.speed_m_s - t.speed_lp_m_s);
  if (!enc_ok || !(track_[0].fresh || track_[1].fresh)) return;
  failed = failed || ekf_.update_tracks(track_[0].speed_m_s, track_[1].speed_m_s, g[2],
                                        track_[0].speed_lp_m_s,
                                        track_[1].speed_lp_m_s) == UpdateResult::Numerical;
  const bool at_rest = std::abs(track_[0].speed_m_s) <= config_.stationary_speed_m_s &&
                       std::abs(track_[1].speed_m_s) <= config_.stationary_speed_m_s;
  const bool still = imu_ok && std::abs(g[0] - ekf_.state()[kBgx]) < config_.zupt_max_rate_rad_s &&
                     std::abs(g[1] - ekf_.state()[kBgy]) < config_.zupt_max_rate_rad_s &&
                     std::abs(g[2] - ekf_.state()[kBgz]) < config_.zupt_max_rate_rad_s;
  if (at_rest && still && gyro_fresh_)
    failed = failed || ekf_.update_zero_velocity(g) == UpdateResult::Numerical;
}

// Track acceleration (low-passed derivative of the mean track speed): steady tracks make the
// accelerometer a tilt reference. failed: as in update_tracks.
void OdometryNode::update_tilt(int64_t now_us, double dt, const double* g, bool imu_ok,
                               bool& failed) {
  // Over a 0.5 s ring of the mean track speed: MotorSpeed's 0.33 mm/s resolution and noise make
  // a 10 ms difference useless.
  const double u_mean = 0.5 * (track_[0].speed_m_s + track_[1].speed_m_s);
  const double u_old = u_ring_[u_ring_head_];
  u_ring_[u_ring_head_] = u_mean;
  u_ring_head_ = (u_ring_head_ + 1) % kURing;
  if (u_ring_fill_ < kURing) ++u_ring_fill_;
  track_accel_ = u_ring_fill_ < kURing ? 1e9 : (u_mean - u_old) / (kURing * dt);
  const bool steady = std::abs(track_accel_) < config_.steady_track_accel_m_s2 &&
                      std::abs(g[2] - ekf_.state()[kBgz]) < config_.steady_yaw_rate_rad_s;
  if (imu_ok && accel_fresh_ && now_us - accel_time_us_ <= config_.stale_us)
    failed = failed || ekf_.update_accel(accel_, g[2], steady) == UpdateResult::Numerical;
}

// The fix received since the last step: ignored, too old, or fused. failed: as in update_tracks.
void OdometryNode::update_pending_fix(int64_t now_us, bool& failed) {
  if (!fix_pending_) return;
  fix_pending_ = false;
  if (!config_.fuse_fixes) {
    ++fixes_ignored_;
  } else if (now_us - pending_fix_utime_ > config_.fix_max_age_us) {
    ++fixes_stale_;
  } else {
    failed = failed || ekf_.update_fix(pending_fix_) == UpdateResult::Numerical;
  }
}

void OdometryNode::update_status(bool enc_ok, bool imu_ok) {
  stale_problem_ = !enc_ok || !imu_ok;  // health_problem() while it lasts
  if (!enc_ok || !imu_ok) {
    set_status(odometry_state_t::STATUS_DEGRADED,
               !imu_ok ? "stale IMU frames: dead reckoning on encoders"
                       : "stale encoder frames: speed from the IMU only");
  } else if (std::sqrt(ekf_.covariance()(kX, kX) + ekf_.covariance()(kY, kY)) >
             0.5 * config_.max_position_std_m) {
    set_status(odometry_state_t::STATUS_DEGRADED, "position uncertainty large: needs a fix");
  } else {
    set_status(odometry_state_t::STATUS_OK, hazard_.active() ? "immobilized: slip" : "tracking");
  }
}

void OdometryNode::integrate_baselines(double dt) {
  const TrackGeometry& geo = config_.filter.geometry;
  double ds[2];
  for (int s = 0; s < 2; ++s) {
    ds[s] =
        track_[s].fresh ? track_displacement_m(geo, track_[s].count, track_[s].count_used) : 0.0;
  }
  const double d = 0.5 * (ds[0] + ds[1]);
  integrate_planar(enc_pose_, d, (ds[1] - ds[0]) / geo.track_gauge_m);  // Eq. 3.69, S = 0
  const bool imu_ok = gyro_time_us_ >= 0;
  const double r = imu_ok ? gyro_[2] - static_gyro_bias_[2] : 0.0;
  integrate_planar(enc_gyro_pose_, d, r * dt);
  distance_m_ += std::abs(ekf_.state()[kV]) * dt;
}

void OdometryNode::check_divergence(int64_t now_us) {
  const StateMatrix& P = ekf_.covariance();
  const double pos_std = std::sqrt(P(kX, kX) + P(kY, kY));
  if (pos_std > config_.max_position_std_m) ++large_uncertainty_steps_;
  if (consecutive_failures_ >= config_.max_consecutive_failures ||
      pos_std > config_.max_position_std_m) {
    // Re-initialise at the last good estimate (position, heading) with the initial uncertainty.
    InitialState s = config_.initial;
    s.x_m = last_good_x_[kX];
    s.y_m = last_good_x_[kY];
    s.yaw_rad = last_good_x_[kYaw];
    s.roll_rad = last_good_x_[kRoll];
    s.pitch_rad = last_good_x_[kPitch];
    for (int i = 0; i < 3; ++i) s.gyro_bias_rad_s[i] = static_gyro_bias_[i];
    s.position_std_m = std::max(s.position_std_m, 0.1 * config_.max_position_std_m);
    ekf_.initialize(s);
    ++reinits_;
    consecutive_failures_ = 0;
    set_status(odometry_state_t::STATUS_DIVERGED,
               "diverged: re-initialised at the last good state");
    (void)now_us;
    return;
  }
  if (consecutive_failures_ == 0) last_good_x_ = ekf_.state();
  if (status_ == odometry_state_t::STATUS_DIVERGED)
    set_status(odometry_state_t::STATUS_OK, "tracking");
}

void OdometryNode::set_status(int8_t status, const char* detail) {
  status_ = status;
  state_msg_.status = status;
  state_msg_.detail.assign(detail);  // fits the reserved capacity: no allocation
}

void OdometryNode::publish_state(int64_t now_us, core::NodeOutputs& out) {
  odometry_state_t& m = state_msg_;
  const StateVector& x = ekf_.state();
  const StateMatrix& P = ekf_.covariance();
  m.utime = now_us;
  m.position_m[0] = x[kX];
  m.position_m[1] = x[kY];
  m.rpy_rad[0] = x[kRoll];
  m.rpy_rad[1] = x[kPitch];
  m.rpy_rad[2] = x[kYaw];
  m.speed_m_s = x[kV];
  m.accel_m_s2 = x[kA];
  m.yaw_rate_rad_s = gyro_[2] - x[kBgz];
  for (int s = 0; s < 2; ++s) {
    m.slip[s] = x[kSlipL + s];
    m.track_speed_m_s[s] = track_[s].speed_m_s;
  }
  for (int i = 0; i < 3; ++i) m.gyro_bias_rad_s[i] = x[kBgx + i];
  m.accel_bias_x_m_s2 = x[kBax];
  const int idx[3] = {kX, kY, kYaw};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) m.pose_covariance[i][j] = P(idx[i], idx[j]);
  for (int i = 0; i < kStateSize; ++i) m.state_std[i] = std::sqrt(std::max(0.0, P(i, i)));
  const InnovationStats* st[4] = {&ekf_.tracks_stats(), &ekf_.accel_stats(), &ekf_.zupt_stats(),
                                  &ekf_.fix_stats()};
  for (int k = 0; k < 4; ++k) {
    m.nis_last[k] = st[k]->last_nis;
    m.nis_mean[k] = st[k]->mean_nis();
    m.fused[k] = st[k]->fused;
    m.gated[k] = st[k]->gated;
  }
  m.immobilized = hazard_.active() ? 1 : 0;
  m.hazard_tracks = static_cast<int8_t>(hazard_.tracks());
  m.hazard_above_s = hazard_.above_s(now_us);
  m.hazard_raised = hazard_.raised();
  m.encoder_pose[0] = enc_pose_.x_m;
  m.encoder_pose[1] = enc_pose_.y_m;
  m.encoder_pose[2] = enc_pose_.yaw_rad;
  m.encoder_gyro_pose[0] = enc_gyro_pose_.x_m;
  m.encoder_gyro_pose[1] = enc_gyro_pose_.y_m;
  m.encoder_gyro_pose[2] = enc_gyro_pose_.yaw_rad;
  m.distance_m = distance_m_;
  out.lcm.publish(msgs::kOdometry, m);
}

void OdometryNode::publish_pose(int64_t now_us, core::NodeOutputs& out) {
  const StateVector& x = ekf_.state();
  const StateMatrix& P = ekf_.covariance();
  if (!ekf_.initialized() || status_ == odometry_state_t::STATUS_DIVERGED) return;
  pose_t& p = pose_msg_;
  p.utime = now_us;
  p.position_m[0] = x[kX];
  p.position_m[1] = x[kY];
  p.position_m[2] = 0.0;  // height is not estimated
  p.rpy_rad[0] = x[kRoll];
  p.rpy_rad[1] = x[kPitch];
  p.rpy_rad[2] = x[kYaw];
  const double cy = std::cos(0.5 * x[kYaw]), sy = std::sin(0.5 * x[kYaw]);
  const double cp = std::cos(0.5 * x[kPitch]), sp = std::sin(0.5 * x[kPitch]);
  const double cr = std::cos(0.5 * x[kRoll]), sr = std::sin(0.5 * x[kRoll]);
  p.orientation[0] = cr * cp * cy + sr * sp * sy;
  p.orientation[1] = sr * cp * cy - cr * sp * sy;
  p.orientation[2] = cr * sp * cy + sr * cp * sy;
  p.orientation[3] = cr * cp * sy - sr * sp * cy;
  const double vh = x[kV] * std::cos(x[kPitch]);
  p.velocity_m_s[0] = vh * std::cos(x[kYaw]);
  p.velocity_m_s[1] = vh * std::sin(x[kYaw]);
  p.velocity_m_s[2] = -x[kV] * std::sin(x[kPitch]);
  for (int i = 0; i < 3; ++i) p.angular_velocity_rad_s[i] = gyro_[i] - x[kBgx + i];
  p.position_std_m = std::sqrt(0.5 * (P(kX, kX) + P(kY, kY)));
  // The filter never holds a non-finite state; this guards the derived fields (inputs included).
  bool finite = std::isfinite(p.position_std_m);
  for (int i = 0; i < 3; ++i)
    finite =
        finite && std::isfinite(p.velocity_m_s[i]) && std::isfinite(p.angular_velocity_rad_s[i]);
  if (!finite) {
    ++nan_outputs_suppressed_;
    return;
  }
  out.lcm.publish(msgs::kPose, p);
}

int OdometryNode::counters(core::Counter* out, int max) const {
  const core::Counter all[] = {
      {"can_rx_ok", frames_ok_},
      {"can_rx_rejected", frames_rejected_},
      {"can_rx_lost", static_cast<int64_t>(decoder_.lost_frames())},
      {"stale_encoder_steps", stale_encoder_steps_},
      {"stale_imu_steps", stale_imu_steps_},
      {"align_restarts", aligner_.restarts()},
      {"fix_received", fixes_received_},
      {"fix_fused", ekf_.fix_stats().fused},
      {"fix_rejected_gate", ekf_.fix_stats().gated},
      {"fix_rejected_bad", fixes_bad_ + ekf_.fix_stats().bad_input},
      {"fix_rejected_stale", fixes_stale_},
      {"fix_ignored_not_fused", fixes_ignored_},
      {"tracks_gated", ekf_.tracks_stats().gated},
      {"accel_gated", ekf_.accel_stats().gated},
      {"accel_skipped_dynamic", ekf_.accel_stats().skipped},
      {"bad_input", ekf_.tracks_stats().bad_input + ekf_.accel_stats().bad_input +
                        ekf_.zupt_stats().bad_input + ekf_.predict_bad_input()},
      {"numerical_failures", ekf_.tracks_stats().numerical + ekf_.accel_stats().numerical +
                                 ekf_.zupt_stats().numerical + ekf_.fix_stats().numerical +
                                 ekf_.predict_numerical()},
      {"reinit_divergence", reinits_},
      {"large_uncertainty_steps", large_uncertainty_steps_},
      {"nan_outputs_suppressed", nan_outputs_suppressed_},
      {"hazard_raised", hazard_.raised()},
  };
  const int n = std::min<int>(max, sizeof all / sizeof all[0]);
  for (int i = 0; i < n; ++i) out[i] = all[i];
  return n;
}

}  // namespace polibot::odometry
