// Sensor-node firmware (IMU node, load-cell node): sample scheduling, saturation, packing.
#include "polibot/firmware/sensor_node.hpp"

#include <cmath>

namespace polibot::firmware {
namespace {
// Saturate like the sensor/ADC would at the DBC range; non-finite stays non-finite (refused).
double saturate(double v, double limit) {
  if (!std::isfinite(v)) return v;
  return v < -limit ? -limit : (v > limit ? limit : v);
}
}  // namespace

SensorNodeBase::SensorNodeBase(const SensorNodeConfig& config, uint8_t default_node_id)
    : config_(config), node_id_(config.node_id == 0 ? default_node_id : config.node_id) {
  const SensorNodeConfig d;
  if (config_.sample_period_us <= 0) config_.sample_period_us = d.sample_period_us;
  if (config_.heartbeat_period_us <= 0) config_.heartbeat_period_us = d.heartbeat_period_us;
  if (node_id_ < 1 || node_id_ > can::kNodeIdMax) node_id_ = default_node_id;
}

void SensorNodeBase::start(int64_t now_us) {
  started_ = true;
  boot_us_ = now_us;
  next_sample_us_ = now_us;
  next_heartbeat_us_ = now_us;
}

bool SensorNodeBase::sample_due(int64_t now_us) {
  if (!started_) start(now_us);
  if (now_us < next_sample_us_) return false;
  next_sample_us_ += config_.sample_period_us;
  if (now_us - next_sample_us_ >= config_.sample_period_us) {
    next_sample_us_ = now_us + config_.sample_period_us;  // far behind: resynchronise
  }
  return true;
}

void SensorNodeBase::push(const CanFrame& frame, int64_t now_us) {
  if (queue_size_ == kQueue) {
    ++tx_overflows_;  // host did not poll: drop the oldest, keep the newest sample
    queue_head_ = (queue_head_ + 1) % kQueue;
    --queue_size_;
  }
  CanFrame& slot = queue_[(queue_head_ + queue_size_) % kQueue];
  slot = frame;
  slot.timestamp_us = now_us;
  ++queue_size_;
}

void SensorNodeBase::sample_failed() {
  ++sample_errors_;
  node_state_ = can::kNodeStateError;  // reported in the heartbeat until a good sample
}

void SensorNodeBase::sample_ok() {
  ++samples_;
  node_state_ = can::kNodeStateOperational;
}

int SensorNodeBase::poll_tx(int64_t now_us, CanFrame* out, int max) {
  if (!started_) start(now_us);
  int n = 0;
  while (queue_size_ > 0 && n < max) {
    out[n] = queue_[queue_head_];
    queue_head_ = (queue_head_ + 1) % kQueue;
    --queue_size_;
    ++n;
  }
  if (now_us >= next_heartbeat_us_ && n < max) {
    const int64_t up = (now_us - boot_us_) / 1000000;
    const can::Heartbeat hb{node_id_, node_state_, static_cast<uint32_t>(up < 0 ? 0 : up)};
    if (encoder_.encode(hb, out[n])) out[n++].timestamp_us = now_us;
    next_heartbeat_us_ += config_.heartbeat_period_us;
    if (now_us - next_heartbeat_us_ >= config_.heartbeat_period_us) {
      next_heartbeat_us_ = now_us + config_.heartbeat_period_us;
    }
  }
  return n;
}

// ---- IMU ---------------------------------------------------------------------------------------
ImuNode::ImuNode(const SensorNodeConfig& config) : SensorNodeBase(config, can::kNodeImu) {}

bool ImuNode::sample(int64_t now_us, const double accel_m_s2[3], const double gyro_rad_s[3]) {
  if (!sample_due(now_us)) return false;
  can::ImuAccel a{};
  can::ImuGyro g{};
  for (int i = 0; i < 3; ++i) {
    a.accel_m_s2[i] = saturate(accel_m_s2[i], can::limits::kAccelM_S2);
    g.gyro_rad_s[i] = saturate(gyro_rad_s[i], can::limits::kGyroRadS);
  }
  CanFrame fa, fg;
  // Encode both or neither, so accel and gyro frames of one sample stay paired.
  can::Encoder probe = encoder_;
  if (!probe.encode(a, fa) || !probe.encode(g, fg)) {
    sample_failed();
    return false;
  }
  encoder_ = probe;
  push(fa, now_us);
  push(fg, now_us);
  sample_ok();
  return true;
}

// ---- load cell ---------------------------------------------------------------------------------
LoadCellNode::LoadCellNode(const SensorNodeConfig& config)
    : SensorNodeBase(config, can::kNodeLoadCell) {}

bool LoadCellNode::sample(int64_t now_us, double axle_force_x_n, double axle_force_z_n,
                          double drive_torque_nm) {
  if (!sample_due(now_us)) return false;
  const can::LoadCell l{saturate(axle_force_x_n, can::limits::kAxleForceN),
                        saturate(axle_force_z_n, can::limits::kAxleForceN),
                        saturate(drive_torque_nm, can::limits::kDriveTorqueNm)};
  CanFrame f;
  if (!encoder_.encode(l, f)) {
    sample_failed();
    return false;
  }
  push(f, now_us);
  sample_ok();
  return true;
}

}  // namespace polibot::firmware
