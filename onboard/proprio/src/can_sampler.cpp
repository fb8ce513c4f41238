#include "polibot/proprio/can_sampler.hpp"

#include <climits>

namespace polibot::proprio {
namespace {
int bit_index(uint32_t input) {
  int i = 0;
  while (!(input & 1u)) {
    input >>= 1;
    ++i;
  }
  return i;
}
}  // namespace

CanSampler::CanSampler(const SamplerConfig& config) : config_(config) {
  for (int64_t& t : input_time_us_) t = INT64_MIN;
}

bool CanSampler::on_frame(const can::CanFrame& frame) {
  if (decoder_.decode(frame, decoded_) != can::Reject::None) return false;
  const int64_t t = frame.timestamp_us;
  const can::DecodedFrame& d = decoded_;
  switch (d.kind) {
    case can::FrameKind::MotorStatus1: {
      const int s = d.status1.side == can::Side::Left ? 0 : 1;
      state_.sprocket_rad_s[s] = d.status1.motor_speed_rad_s / config_.gear_ratio;
      state_.node_time_us[s] = t;
      input_time_us_[bit_index(s == 0 ? kInSpeedLeft : kInSpeedRight)] = t;
      break;
    }
    case can::FrameKind::MotorStatus2: {
      const int s = d.status2.side == can::Side::Left ? 0 : 1;
      state_.current_a[s] = d.status2.current_a;
      state_.pwm[s] = d.status2.pwm_duty;
      state_.bus_v[s] = d.status2.bus_voltage_v;
      state_.node_time_us[s] = t;
      if (s == 0) {
        input_time_us_[bit_index(kInCurrent)] = t;
        input_time_us_[bit_index(kInPwm)] = t;
        input_time_us_[bit_index(kInBusVoltage)] = t;
      }
      break;
    }
    case can::FrameKind::MotorStatus3: {
      const int s = d.status3.side == can::Side::Left ? 0 : 1;
      state_.temp_c[s] = d.status3.temperature_c;
      break;
    }
    case can::FrameKind::ImuAccel:
      for (int a = 0; a < 3; ++a) state_.accel_m_s2[a] = d.accel.accel_m_s2[a];
      state_.node_time_us[2] = t;
      input_time_us_[bit_index(kInAccel)] = t;
      break;
    case can::FrameKind::ImuGyro:
      for (int a = 0; a < 3; ++a) state_.gyro_rad_s[a] = d.gyro.gyro_rad_s[a];
      state_.node_time_us[2] = t;
      input_time_us_[bit_index(kInGyro)] = t;
      break;
    case can::FrameKind::LoadCell:
      state_.fx_n = d.load_cell.axle_force_x_n;
      state_.fz_n = d.load_cell.axle_force_z_n;
      state_.td_nm = d.load_cell.drive_torque_nm;
      state_.node_time_us[3] = t;
      input_time_us_[bit_index(kInLoadCell)] = t;
      break;
    default:
      break;  // commands and heartbeats carry no signal
  }
  return true;
}

void CanSampler::sample(int64_t now_us, SignalInputs& out, uint32_t& ever_seen) const {
  out.fx_n = state_.fx_n;
  out.fz_n = state_.fz_n;
  out.td_nm = state_.td_nm;
  out.current_a = state_.current_a[0];
  out.pwm = state_.pwm[0];
  out.bus_v = state_.bus_v[0];
  out.speed_rad_s[0] = state_.sprocket_rad_s[0];
  out.speed_rad_s[1] = state_.sprocket_rad_s[1];
  for (int a = 0; a < 3; ++a) {
    out.accel_m_s2[a] = state_.accel_m_s2[a];
    out.gyro_rad_s[a] = state_.gyro_rad_s[a];
  }
  out.inputs = 0;
  ever_seen = 0;
  for (int b = 0; b < 8; ++b) {
    const int64_t t = input_time_us_[b];
    if (t == INT64_MIN) continue;
    ever_seen |= 1u << b;
    const int64_t age = now_us - t;
    if (age <= config_.stale_us && age >= -config_.stale_us) out.inputs |= 1u << b;
  }
}

}  // namespace polibot::proprio
