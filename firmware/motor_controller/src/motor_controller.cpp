// Motor-controller firmware: speed PI + command watchdog + protection + status/heartbeat frames.
#include "polibot/firmware/motor_controller.hpp"

#include <cmath>

namespace polibot::firmware {
namespace {

constexpr double kTwoPi = 6.283185307179586;
// An encoder jump faster than this (motor shaft) is physically impossible for this motor: it means
// a broken encoder signal (kFaultEncoder), not motion.
constexpr double kEncoderFaultSpeedRadS = 1.5 * can::limits::kMotorSpeedRadS;

double clamp(double v, double lo, double hi) {
  if (!(v == v)) return 0.0;  // NaN never leaves the firmware
  return v < lo ? lo : (v > hi ? hi : v);
}

}  // namespace

void MotorController::Periodic::advance(int64_t now_us) {
  next_us += period_us;
  // Far behind (host paused, first call late): resynchronise instead of bursting.
  if (now_us - next_us >= period_us) next_us = now_us + period_us;
}

MotorController::MotorController(const MotorControllerConfig& config) : config_(config) {
  const MotorControllerConfig d;
  auto fix = [this](bool bad) {
    if (bad) ++config_errors_;
    return bad;
  };
  if (fix(config_.side != Side::Left && config_.side != Side::Right)) config_.side = d.side;
  if (fix(config_.node_id < 1 || config_.node_id > can::kNodeIdMax)) config_.node_id = d.node_id;
  if (fix(!(config_.kp >= 0.0))) config_.kp = d.kp;
  if (fix(!(config_.ki >= 0.0))) config_.ki = d.ki;
  if (fix(!(config_.integral_limit >= 0.0))) config_.integral_limit = d.integral_limit;
  if (fix(!(config_.integration_band_rad_s > 0.0)))
    config_.integration_band_rad_s = d.integration_band_rad_s;
  if (fix(!(config_.motor_ke_v_s_per_rad >= 0.0)))
    config_.motor_ke_v_s_per_rad = d.motor_ke_v_s_per_rad;
  if (fix(!(config_.pwm_limit > 0.0 && config_.pwm_limit <= 1.0))) config_.pwm_limit = d.pwm_limit;
  if (fix(config_.watchdog_timeout_us <= 0)) config_.watchdog_timeout_us = d.watchdog_timeout_us;
  if (fix(config_.control_period_us <= 0)) config_.control_period_us = d.control_period_us;
  if (fix(config_.status12_period_us <= 0)) config_.status12_period_us = d.status12_period_us;
  if (fix(config_.status3_period_us <= 0)) config_.status3_period_us = d.status3_period_us;
  if (fix(config_.heartbeat_period_us <= 0)) config_.heartbeat_period_us = d.heartbeat_period_us;
  if (fix(config_.encoder_counts_per_rev <= 0))
    config_.encoder_counts_per_rev = d.encoder_counts_per_rev;
  if (fix(!(config_.gear_ratio > 0.0))) config_.gear_ratio = d.gear_ratio;
  if (fix(config_.speed_window < 1 || config_.speed_window > kMaxWindow - 1))
    config_.speed_window = d.speed_window;
  status12_.period_us = config_.status12_period_us;
  status3_.period_us = config_.status3_period_us;
  heartbeat_.period_us = config_.heartbeat_period_us;
}

void MotorController::start(int64_t now_us) {
  started_ = true;
  boot_us_ = now_us;
  next_control_us_ = now_us;
  status12_.next_us = now_us;
  status3_.next_us = now_us;
  heartbeat_.next_us = now_us;
}

void MotorController::on_can(const CanFrame& frame) {
  const bool ours = frame.id == can::kIdMotorCmd && !(frame.flags & CanFrame::kFlagExtended);
  if (!ours && !(frame.flags & CanFrame::kFlagError)) {
    ++ignored_frames_;  // other nodes' traffic
    return;
  }
  can::DecodedFrame decoded;
  if (decoder_.decode(frame, decoded) != can::Reject::None) return;  // counted by reason
  command_ = decoded.motor_command;
  command_pending_ = true;
  ++commands_accepted_;
}

double MotorController::control_step(int64_t now_us, int32_t encoder_count, double current_a,
                                     double bus_voltage_v, double temperature_c) {
  if (!started_) start(now_us);
  encoder_count_ = encoder_count;
  current_a_ = current_a;
  bus_voltage_v_ = bus_voltage_v;
  temperature_c_ = temperature_c;
  if (now_us < next_control_us_) return duty_;
  next_control_us_ += config_.control_period_us;
  if (next_control_us_ <= now_us) next_control_us_ = now_us + config_.control_period_us;

  // A command that arrived since the last step counts as received now (our clock, not the
  // sender's: the watchdog must not depend on the bus timestamps).
  if (command_pending_) {
    command_pending_ = false;
    have_command_ = true;
    last_command_us_ = now_us;
    faults_ = static_cast<uint8_t>(faults_ & ~can::kFaultCommandWatchdog);
  }

  // Speed estimate: count difference over the last speed_window periods (one count per period
  // at 1 kHz would be 1.5 rad/s of quantisation; the window trades delay for resolution).
  const int capacity = config_.speed_window + 1;
  window_time_us_[window_head_] = now_us;
  window_count_[window_head_] = encoder_count;
  const int newest = window_head_;
  window_head_ = (window_head_ + 1) % capacity;
  if (window_size_ < capacity) ++window_size_;
  const int oldest = window_size_ < capacity ? 0 : window_head_;
  const int64_t dt_us = window_time_us_[newest] - window_time_us_[oldest];
  bool encoder_fault = false;
  if (dt_us > 0) {
    // wrap-safe int32 difference
    const int32_t dcount = static_cast<int32_t>(static_cast<uint32_t>(window_count_[newest]) -
                                                static_cast<uint32_t>(window_count_[oldest]));
    const double speed = static_cast<double>(dcount) * kTwoPi /
                         static_cast<double>(config_.encoder_counts_per_rev) /
                         (static_cast<double>(dt_us) * 1e-6);
    encoder_fault = std::fabs(speed) > kEncoderFaultSpeedRadS;
    if (!encoder_fault) speed_rad_s_ = speed;
  }

  // Protection faults: hold while the condition lasts. Non-finite readings are sensor faults.
  uint8_t hw = 0;
  if (!(std::fabs(current_a) <= config_.overcurrent_a)) hw |= can::kFaultOvercurrent;
  if (!(temperature_c <= config_.overtemperature_c)) hw |= can::kFaultOvertemperature;
  if (!(bus_voltage_v >= config_.undervoltage_v)) hw |= can::kFaultUndervoltage;
  if (encoder_fault) hw |= can::kFaultEncoder;

  // Command watchdog (also from boot: no command within the timeout after power-up).
  const int64_t since = now_us - (have_command_ ? last_command_us_ : boot_us_);
  if (since > config_.watchdog_timeout_us) {
    faults_ |= can::kFaultCommandWatchdog;
    have_command_ = false;  // disabled until a new command arrives
  }
  faults_ = static_cast<uint8_t>((faults_ & can::kFaultCommandWatchdog) | hw);

  if (hw != 0) {
    state_ = can::kStateFault;
  } else if (!have_command_ || !command_.enable) {
    state_ = can::kStateDisabled;
  } else {
    state_ = can::kStateEnabled;
  }
  if (state_ != can::kStateEnabled) {
    duty_ = 0.0;
    integral_ = 0.0;
    target_rad_s_ = 0.0;
    return duty_;
  }

  // Feedforward + speed PI on the motor shaft (target: sprocket speed x gear ratio tau).
  const int side = static_cast<int>(config_.side);
  target_rad_s_ = (command_.mode == can::kModeStop)
                      ? 0.0
                      : command_.speed_target_rad_s[side] * config_.gear_ratio;
  const double dt = static_cast<double>(config_.control_period_us) * 1e-6;
  const double error = target_rad_s_ - speed_rad_s_;
  const double previous_integral = integral_;
  if (std::fabs(error) < config_.integration_band_rad_s) integral_ += error * dt;
  if (config_.ki > 0.0) {
    const double limit = config_.integral_limit / config_.ki;
    integral_ = clamp(integral_, -limit, limit);
  } else {
    integral_ = 0.0;
  }
  // Bus voltage is > undervoltage_v here (else a fault above), so the division is safe.
  const double feedforward = config_.motor_ke_v_s_per_rad * target_rad_s_ / bus_voltage_v;
  const double unsaturated = feedforward + config_.kp * error + config_.ki * integral_;
  const double duty = clamp(unsaturated, -config_.pwm_limit, config_.pwm_limit);
  // Anti-windup: while saturated, do not integrate further in the saturating direction.
  if (duty != unsaturated && error * unsaturated > 0.0) integral_ = previous_integral;
  duty_ = duty;
  return duty_;
}

int MotorController::poll_tx(int64_t now_us, CanFrame* out, int max) {
  if (!started_) start(now_us);
  int n = 0;
  const Side side = config_.side;
  if (status12_.due(now_us) && n + 2 <= max) {
    can::MotorStatus1 s1{
        side, encoder_count_,
        clamp(speed_rad_s_, -can::limits::kMotorSpeedRadS, can::limits::kMotorSpeedRadS)};
    can::MotorStatus2 s2{side, clamp(current_a_, -can::limits::kCurrentA, can::limits::kCurrentA),
                         clamp(duty_, -can::limits::kPwmDuty, can::limits::kPwmDuty),
                         clamp(bus_voltage_v_, 0.0, can::limits::kBusVoltageMaxV)};
    if (encoder_.encode(s1, out[n])) out[n++].timestamp_us = now_us;
    if (encoder_.encode(s2, out[n])) out[n++].timestamp_us = now_us;
    status12_.advance(now_us);
  }
  if (status3_.due(now_us) && n < max) {
    can::MotorStatus3 s3{
        side, clamp(temperature_c_, can::limits::kTemperatureMinC, can::limits::kTemperatureMaxC),
        faults_, state_};
    if (encoder_.encode(s3, out[n])) out[n++].timestamp_us = now_us;
    status3_.advance(now_us);
  }
  if (heartbeat_.due(now_us) && n < max) {
    const uint8_t node_state = state_ == can::kStateFault    ? can::kNodeStateError
                               : next_control_us_ > boot_us_ ? can::kNodeStateOperational
                                                             : can::kNodeStateBoot;
    const int64_t up = (now_us - boot_us_) / 1000000;
    can::Heartbeat hb{config_.node_id, node_state, static_cast<uint32_t>(up < 0 ? 0 : up)};
    if (encoder_.encode(hb, out[n])) out[n++].timestamp_us = now_us;
    heartbeat_.advance(now_us);
  }
  return n;
}

}  // namespace polibot::firmware
