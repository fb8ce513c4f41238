#pragma once
// CAN frames -> latest decoded sensor values -> synchronous SignalInputs samples on the node clock.
// Shared by the onboard node and by polibot-terrain's log reader, so both sample identically.
// Decoding is the project codec's (firmware/can, polibot::can::Decoder). No allocation.
#include <cstdint>

#include "polibot/can/can_frame.hpp"
#include "polibot/can/polibot_codec.hpp"
#include "polibot/proprio/signals.hpp"

namespace polibot::proprio {

struct SamplerConfig {
  double gear_ratio = 30;    // tau: motor speed = tau * sprocket speed
  int64_t stale_us = 50000;  // an input older than this at a sample instant is stale
};

// Latest decoded values (for POLIBOT_SENSORS), SI units.
struct SensorState {
  double accel_m_s2[3] = {}, gyro_rad_s[3] = {};
  double sprocket_rad_s[2] = {}, current_a[2] = {}, pwm[2] = {}, bus_v[2] = {}, temp_c[2] = {};
  double fx_n = 0, fz_n = 0, td_nm = 0;
  // Time of the newest frame per node: 0 motor L (status1/2), 1 motor R, 2 IMU, 3 load cell; -1
  // never.
  int64_t node_time_us[4] = {-1, -1, -1, -1};
};

class CanSampler {
 public:
  explicit CanSampler(const SamplerConfig& config);
  // Decodes one frame; true if the codec accepted it.
  bool on_frame(const can::CanFrame& frame);
  // The sample at now_us. inputs bits are set for inputs whose latest frame is at most stale_us old
  // (and not newer than now_us + stale_us). ever_seen: inputs received at least once.
  void sample(int64_t now_us, SignalInputs& out, uint32_t& ever_seen) const;
  const SensorState& state() const { return state_; }
  uint64_t accepted() const { return decoder_.accepted(); }
  uint64_t rejected() const { return decoder_.rejected_total(); }
  const can::Decoder& decoder() const { return decoder_; }

 private:
  SamplerConfig config_;
  can::Decoder decoder_;
  can::DecodedFrame decoded_{};
  SensorState state_;
  int64_t input_time_us_[8];  // per Input bit; INT64_MIN = never
};

}  // namespace polibot::proprio
