#pragma once
// Motor-controller firmware of one track (left or right): DC motor 350 W / 24 V, gearbox 30,
// quadrature encoder on the motor shaft. Runs on the microcontroller and, unchanged, inside the
// simulator (firmware in the loop) and in host unit tests.
//
//   - on_can(): takes MOTOR_CMD frames (decoded and validated with the codec; bad frames are
//     ignored and counted by reason in decoder()). Other ids are ignored (counted in
//     ignored_frames()).
//   - control_step(): every control period (1 ms), speed PI on the motor-shaft speed estimated from
//     encoder count differences over a short window; returns the PWM duty -1..1.
//     Back-EMF feedforward (ke x target / bus voltage) plus PI with anti-windup.
//     Watchdog: no valid command for more than watchdog_timeout_us -> duty 0, fault bit3
//     (kFaultCommandWatchdog), state disabled, until a new valid command arrives.
//     Protection: over-current, over-temperature, under-voltage set their fault bit and force duty
//     0 (state fault) while the condition lasts.
//   - poll_tx(): the status frames and heartbeat that are due at now_us.
// Heap-free, no exceptions, no RTTI; time only from the now_us arguments.
#include <cstdint>

#include "polibot/can/can_frame.hpp"
#include "polibot/can/polibot_codec.hpp"

namespace polibot::firmware {

using can::CanFrame;
using can::Side;

struct MotorControllerConfig {
  Side side = Side::Left;
  uint8_t node_id = can::kNodeMcLeft;  // heartbeat id 0x700 + node_id
  double kp = 0.004;                   // PWM duty per (rad/s) of motor-shaft speed error
  double ki = 0.08;             // PWM duty per (rad/s * s); kp/ki = 50 ms ~ motor time constant
  double integral_limit = 0.8;  // |ki * integral| limit, duty (anti-windup)
  // Back-EMF feedforward: duty_ff = ke * target / bus voltage, so the PI only corrects the load
  // and model error (a 350 W / 24 V motor runs ~420 rad/s at no load: ke ~ 24 / 420). 0 = off.
  double motor_ke_v_s_per_rad = 0.057;
  // The integrator only runs while |error| is below this band (motor rad/s): large transients are
  // handled by feedforward + P, so the integral does not wind up during them (no slow tail).
  double integration_band_rad_s = 30.0;
  double pwm_limit = 0.95;                // |duty| limit
  int64_t watchdog_timeout_us = 300000;   // command watchdog
  int64_t control_period_us = 1000;       // PI period
  int64_t status12_period_us = 10000;     // MC_x_STATUS1 / STATUS2 period (100 Hz)
  int64_t status3_period_us = 100000;     // MC_x_STATUS3 period (10 Hz)
  int64_t heartbeat_period_us = 1000000;  // HEARTBEAT period (1 Hz)
  int32_t encoder_counts_per_rev = 4096;  // quadrature counts per motor revolution (4 x 1024)
  double gear_ratio = 30.0;               // tau: motor speed = gear_ratio x sprocket speed
  int speed_window = 10;                  // control periods the speed estimate spans (1..32)
  double overcurrent_a = 60.0;            // |current| above -> kFaultOvercurrent
  double overtemperature_c = 120.0;       // temperature above -> kFaultOvertemperature
  double undervoltage_v = 18.0;           // bus voltage below -> kFaultUndervoltage
};

class MotorController {
 public:
  // Preconditions (checked; a violating value is replaced by the default and config_errors()
  // counts it, since firmware cannot throw): periods > 0, kp/ki >= 0, 0 < pwm_limit <= 1,
  // encoder_counts_per_rev > 0, gear_ratio > 0, speed_window in 1..32, node_id 1..5.
  explicit MotorController(const MotorControllerConfig& config);

  // A CAN frame from the bus (any id). Not real-time critical; never allocates.
  void on_can(const CanFrame& frame);

  // One control step at now_us with the latest measurements: encoder_count (quadrature counts,
  // motor shaft, wraps like an int32 counter), current A, bus voltage V, temperature degC.
  // Runs the PI when a control period has elapsed since the last one (otherwise returns the last
  // duty), so the host may call it at any rate >= 1 kHz. Returns the PWM duty in [-pwm_limit,
  // pwm_limit].
  double control_step(int64_t now_us, int32_t encoder_count, double current_a, double bus_voltage_v,
                      double temperature_c);

  // Writes up to `max` due frames (STATUS1, STATUS2, STATUS3, HEARTBEAT) stamped with now_us to
  // out[0..n) and returns n. Frames that did not fit stay due for the next call.
  int poll_tx(int64_t now_us, CanFrame* out, int max);

  // ---- observation (tests, simulator telemetry) ----
  double duty() const { return duty_; }
  double speed_estimate_rad_s() const { return speed_rad_s_; }  // motor shaft
  double speed_target_rad_s() const { return target_rad_s_; }   // motor shaft
  uint8_t faults() const { return faults_; }
  uint8_t state() const { return state_; }
  uint64_t commands_accepted() const { return commands_accepted_; }
  uint64_t ignored_frames() const { return ignored_frames_; }
  uint32_t config_errors() const { return config_errors_; }
  const can::Decoder& decoder() const { return decoder_; }
  const MotorControllerConfig& config() const { return config_; }

 private:
  static constexpr int kMaxWindow = 32;
  struct Periodic {
    int64_t next_us = 0;
    int64_t period_us = 0;
    bool due(int64_t now_us) const { return now_us >= next_us; }
    void advance(int64_t now_us);
  };
  void start(int64_t now_us);

  MotorControllerConfig config_;
  can::Decoder decoder_;
  can::Encoder encoder_;
  // latest valid command
  bool command_pending_ = false;
  can::MotorCommand command_{};
  bool have_command_ = false;
  int64_t last_command_us_ = 0;
  // timing
  bool started_ = false;
  int64_t boot_us_ = 0;
  int64_t next_control_us_ = 0;
  Periodic status12_, status3_, heartbeat_;
  // speed estimate: ring of (time, count)
  int64_t window_time_us_[kMaxWindow] = {};
  int32_t window_count_[kMaxWindow] = {};
  int window_head_ = 0;
  int window_size_ = 0;
  // controller state and latest measurements
  double integral_ = 0.0;
  double duty_ = 0.0;
  double speed_rad_s_ = 0.0;
  double target_rad_s_ = 0.0;
  int32_t encoder_count_ = 0;
  double current_a_ = 0.0;
  double bus_voltage_v_ = 0.0;
  double temperature_c_ = 0.0;
  uint8_t faults_ = 0;
  uint8_t state_ = can::kStateDisabled;
  uint64_t commands_accepted_ = 0;
  uint64_t ignored_frames_ = 0;
  uint32_t config_errors_ = 0;
};

}  // namespace polibot::firmware
