#pragma once
// Sensor-node firmware: the IMU node (IMU_ACCEL, IMU_GYRO) and the load-cell node (LOADCELL:
// front-left W3 axle forces Fx, Fz and left sprocket drive torque Td). Each node samples at its own
// rate (default 100 Hz), quantizes through the codec (values saturate at the DBC range like a real
// ADC/sensor would), sends with rolling counters, and sends a heartbeat at 1 Hz.
//
// Usage (host or simulator): call sample() with every new sensor reading (any rate); the node
// latches a reading only when its sample period has elapsed (returns true then) and queues the
// frames; poll_tx() hands out the queued frames and due heartbeats stamped with now_us.
// Heap-free, no exceptions, no RTTI; time only from the now_us arguments.
#include <cstdint>

#include "polibot/can/can_frame.hpp"
#include "polibot/can/polibot_codec.hpp"

namespace polibot::firmware {

using can::CanFrame;

struct SensorNodeConfig {
  uint8_t node_id = 0;                    // 0: the node type's default (IMU 3, load cell 4)
  int64_t sample_period_us = 10000;       // 100 Hz
  int64_t heartbeat_period_us = 1000000;  // 1 Hz
};

// Shared behaviour: sample scheduling, the tx queue, heartbeats, error counting.
class SensorNodeBase {
 public:
  int poll_tx(int64_t now_us, CanFrame* out, int max);
  uint64_t samples() const { return samples_; }              // readings latched
  uint64_t sample_errors() const { return sample_errors_; }  // non-finite readings refused
  uint64_t tx_overflows() const { return tx_overflows_; }    // frames dropped, queue full
  uint8_t node_state() const { return node_state_; }
  uint8_t node_id() const { return node_id_; }
  const SensorNodeConfig& config() const { return config_; }

 protected:
  SensorNodeBase(const SensorNodeConfig& config, uint8_t default_node_id);
  // true when a sample is due at now_us (starts the node on the first call)
  bool sample_due(int64_t now_us);
  void push(const CanFrame& frame, int64_t now_us);
  void sample_failed();
  void sample_ok();
  can::Encoder encoder_;

 private:
  static constexpr int kQueue = 8;
  void start(int64_t now_us);
  SensorNodeConfig config_;
  uint8_t node_id_;
  uint8_t node_state_ = can::kNodeStateBoot;
  bool started_ = false;
  int64_t boot_us_ = 0;
  int64_t next_sample_us_ = 0;
  int64_t next_heartbeat_us_ = 0;
  CanFrame queue_[kQueue] = {};
  int queue_head_ = 0;
  int queue_size_ = 0;
  uint64_t samples_ = 0;
  uint64_t sample_errors_ = 0;
  uint64_t tx_overflows_ = 0;
};

class ImuNode : public SensorNodeBase {
 public:
  explicit ImuNode(const SensorNodeConfig& config = {});
  // accel: body-frame specific force incl. gravity, m/s^2; gyro: body rates, rad/s (x, y, z).
  bool sample(int64_t now_us, const double accel_m_s2[3], const double gyro_rad_s[3]);
};

class LoadCellNode : public SensorNodeBase {
 public:
  explicit LoadCellNode(const SensorNodeConfig& config = {});
  // fx, fz: W3 axle forces, N; td: left sprocket drive torque, N*m.
  bool sample(int64_t now_us, double axle_force_x_n, double axle_force_z_n, double drive_torque_nm);
};

}  // namespace polibot::firmware
