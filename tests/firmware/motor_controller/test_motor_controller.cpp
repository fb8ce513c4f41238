// Motor-controller firmware on the host: the speed PI against a first-order DC motor model, the
// command watchdog, protection faults, frame rates, bad-frame handling, and no heap in the steps.
#include <gtest/gtest.h>

#include <climits>
#include <cmath>
#include <cstring>
#include <map>
#include <vector>

#include "polibot/core/alloc_counter.hpp"
#include "polibot/firmware/motor_controller.hpp"

namespace pc = polibot::can;
namespace fw = polibot::firmware;
using pc::CanFrame;

namespace {
constexpr double kTwoPi = 6.283185307179586;

// First-order DC motor (speed responds to duty with gain K and time constant T), integrated at a
// finer step than the controller, with a quadrature encoder on the shaft.
struct MotorModel {
  double gain_rad_s_per_duty = 400.0;  // no-load motor speed at duty 1 (24 V, ~3800 rpm)
  double time_constant_s = 0.05;
  double speed = 0.0;  // motor shaft rad/s
  double angle = 0.0;  // motor shaft rad
  int32_t offset = 0;  // encoder count at angle 0
  void advance(double duty, double dt) {
    const int sub = 10;
    for (int i = 0; i < sub; ++i) {
      speed += (gain_rad_s_per_duty * duty - speed) / time_constant_s * (dt / sub);
      angle += speed * (dt / sub);
    }
  }
  int32_t encoder(int32_t counts_per_rev) const {
    const int64_t c = static_cast<int64_t>(std::floor(angle / kTwoPi * counts_per_rev));
    return static_cast<int32_t>(static_cast<uint32_t>(offset) + static_cast<uint32_t>(c));
  }
};

struct Rig {
  explicit Rig(fw::MotorControllerConfig c = {}) : mc(c) {}
  fw::MotorController mc;
  MotorModel motor;
  pc::Encoder planner;  // the onboard side sending MOTOR_CMD
  int64_t now_us = 0;
  double current_a = 2.0, bus_v = 24.0, temp_c = 30.0;

  void command(double left, double right, bool enable = true, uint8_t mode = pc::kModeSpeed) {
    CanFrame f;
    ASSERT_TRUE(planner.encode(pc::MotorCommand{{left, right}, enable, mode}, f));
    f.timestamp_us = now_us;
    mc.on_can(f);
  }
  // Runs for `ms` milliseconds at 1 kHz; resends the command every 100 ms while `keep` is true.
  void run(int ms, double left, double right, bool keep = true) {
    for (int i = 0; i < ms; ++i) {
      if (keep && now_us % 100000 == 0) command(left, right);
      const double duty = mc.control_step(now_us, motor.encoder(mc.config().encoder_counts_per_rev),
                                          current_a, bus_v, temp_c);
      motor.advance(duty, 1e-3);
      now_us += 1000;
    }
  }
};
}  // namespace

TEST(MotorController, PiTracksASpeedStepOnAFirstOrderMotor) {
  Rig r;                               // left side
  const double sprocket_target = 5.0;  // rad/s
  const double motor_target = sprocket_target * r.mc.config().gear_ratio;
  double peak = 0.0;
  for (int i = 0; i < 1000; ++i) {
    r.run(1, sprocket_target, -3.0);
    peak = std::max(peak, r.motor.speed);
  }
  EXPECT_DOUBLE_EQ(r.mc.speed_target_rad_s(), motor_target);      // own side, times gear ratio
  EXPECT_NEAR(r.motor.speed, motor_target, 0.02 * motor_target);  // within 2 % after 1 s
  EXPECT_NEAR(r.mc.speed_estimate_rad_s(), motor_target, 0.02 * motor_target);
  EXPECT_LT(peak, 1.2 * motor_target);  // overshoot below 20 %
  EXPECT_EQ(r.mc.state(), pc::kStateEnabled);
  EXPECT_EQ(r.mc.faults(), 0);
}

TEST(MotorController, RightControllerFollowsTheRightTarget) {
  fw::MotorControllerConfig c;
  c.side = pc::Side::Right;
  c.node_id = pc::kNodeMcRight;
  Rig r(c);
  r.run(1000, 5.0, -3.0);
  const double target = -3.0 * c.gear_ratio;
  EXPECT_NEAR(r.motor.speed, target, 0.02 * std::fabs(target));
}

TEST(MotorController, SettlesFasterThanHalfASecond) {
  Rig r;
  const double target = 4.0 * r.mc.config().gear_ratio;
  r.run(500, 4.0, 4.0);
  EXPECT_NEAR(r.motor.speed, target, 0.05 * target);
}

TEST(MotorController, DutyStaysWithinThePwmLimit) {
  fw::MotorControllerConfig c;
  c.pwm_limit = 0.5;
  Rig r(c);
  double max_duty = 0.0;
  for (int i = 0; i < 500; ++i) {
    r.run(1, 20.0, 20.0);  // 600 rad/s motor: beyond what duty 0.5 reaches
    max_duty = std::max(max_duty, std::fabs(r.mc.duty()));
  }
  EXPECT_DOUBLE_EQ(max_duty, 0.5);
  // Anti-windup: when the target drops to reachable, no long saturated tail.
  r.run(300, 2.0, 2.0);
  EXPECT_NEAR(r.motor.speed, 2.0 * c.gear_ratio, 0.05 * 2.0 * c.gear_ratio);
}

TEST(MotorController, WatchdogStopsTheMotorAfterTheTimeout) {
  Rig r;
  r.run(1000, 5.0, 5.0);
  ASSERT_EQ(r.mc.state(), pc::kStateEnabled);
  const int64_t last_command_us = 900000;  // run() sent the last one at t = 0.9 s
  const int64_t timeout = r.mc.config().watchdog_timeout_us;
  // Commands stop. Still running just before the timeout...
  r.run(static_cast<int>((last_command_us + timeout - r.now_us) / 1000) - 1, 0, 0, false);
  EXPECT_NE(r.mc.duty(), 0.0);
  EXPECT_EQ(r.mc.faults() & pc::kFaultCommandWatchdog, 0);
  // ...stopped after it.
  r.run(3, 0, 0, false);
  EXPECT_EQ(r.mc.duty(), 0.0);
  EXPECT_NE(r.mc.faults() & pc::kFaultCommandWatchdog, 0);
  EXPECT_EQ(r.mc.state(), pc::kStateDisabled);
  r.run(500, 0, 0, false);
  EXPECT_LT(std::fabs(r.motor.speed), 1.0);  // coasted to (near) standstill, duty 0 throughout
  // STATUS3 reports it.
  CanFrame out[8];
  const int n = r.mc.poll_tx(r.now_us, out, 8);
  pc::Decoder d;
  bool seen = false;
  for (int i = 0; i < n; ++i) {
    pc::DecodedFrame f;
    if (d.decode(out[i], f) == pc::Reject::None && f.kind == pc::FrameKind::MotorStatus3) {
      EXPECT_NE(f.status3.faults & pc::kFaultCommandWatchdog, 0);
      EXPECT_EQ(f.status3.state, pc::kStateDisabled);
      seen = true;
    }
  }
  EXPECT_TRUE(seen);
  // A new command re-enables and clears the watchdog fault.
  r.run(200, 5.0, 5.0);
  EXPECT_EQ(r.mc.state(), pc::kStateEnabled);
  EXPECT_EQ(r.mc.faults() & pc::kFaultCommandWatchdog, 0);
  EXPECT_GT(r.motor.speed, 0.5 * 5.0 * r.mc.config().gear_ratio);
}

TEST(MotorController, WatchdogTripsWhenNoCommandEverArrives) {
  Rig r;
  r.run(static_cast<int>(r.mc.config().watchdog_timeout_us / 1000) + 5, 0, 0, false);
  EXPECT_NE(r.mc.faults() & pc::kFaultCommandWatchdog, 0);
  EXPECT_EQ(r.mc.duty(), 0.0);
}

TEST(MotorController, DisableAndStopMode) {
  Rig r;
  r.run(800, 5.0, 5.0);
  r.command(5.0, 5.0, false);
  r.run(1, 0, 0, false);
  EXPECT_EQ(r.mc.state(), pc::kStateDisabled);
  EXPECT_EQ(r.mc.duty(), 0.0);
  // Stop mode: powered, actively brought to zero speed.
  Rig s;
  s.run(800, 5.0, 5.0);
  for (int i = 0; i < 5; ++i) {
    s.command(5.0, 5.0, true, pc::kModeStop);
    s.run(100, 0, 0, false);
  }
  EXPECT_EQ(s.mc.state(), pc::kStateEnabled);
  EXPECT_EQ(s.mc.speed_target_rad_s(), 0.0);
  EXPECT_LT(std::fabs(s.motor.speed), 0.02 * 5.0 * s.mc.config().gear_ratio);
}

TEST(MotorController, ProtectionFaultsForceDutyZero) {
  struct Case {
    double current, bus, temp;
    uint8_t bit;
  };
  const fw::MotorControllerConfig c;
  for (const Case& k : {Case{c.overcurrent_a + 1, 24, 30, pc::kFaultOvercurrent},
                        Case{2, c.undervoltage_v - 1, 30, pc::kFaultUndervoltage},
                        Case{2, 24, c.overtemperature_c + 1, pc::kFaultOvertemperature},
                        Case{NAN, 24, 30, pc::kFaultOvercurrent}}) {
    Rig r;
    r.run(300, 5.0, 5.0);
    r.current_a = k.current;
    r.bus_v = k.bus;
    r.temp_c = k.temp;
    r.run(2, 5.0, 5.0);
    EXPECT_EQ(r.mc.state(), pc::kStateFault);
    EXPECT_NE(r.mc.faults() & k.bit, 0);
    EXPECT_EQ(r.mc.duty(), 0.0);
    // Clears when the condition does.
    r.current_a = 2;
    r.bus_v = 24;
    r.temp_c = 30;
    r.run(2, 5.0, 5.0);
    EXPECT_EQ(r.mc.state(), pc::kStateEnabled);
  }
}

TEST(MotorController, SpeedEstimateSurvivesEncoderWrap) {
  Rig r;
  r.motor.offset = INT32_MAX - 2000;  // wraps after a fraction of a revolution
  r.run(1000, 5.0, 5.0);
  const double target = 5.0 * r.mc.config().gear_ratio;
  EXPECT_NEAR(r.mc.speed_estimate_rad_s(), target, 0.02 * target);
  EXPECT_EQ(r.mc.faults() & pc::kFaultEncoder, 0);
}

TEST(MotorController, ImpossibleEncoderJumpIsAnEncoderFault) {
  Rig r;
  r.run(300, 5.0, 5.0);
  r.motor.offset += 100000;  // ~24 revolutions in one millisecond
  r.run(1, 5.0, 5.0);
  EXPECT_NE(r.mc.faults() & pc::kFaultEncoder, 0);
  EXPECT_EQ(r.mc.duty(), 0.0);
}

TEST(MotorController, StatusAndHeartbeatRates) {
  Rig r;
  std::map<uint32_t, int> count;
  std::map<uint32_t, int64_t> first, last;
  pc::Decoder d;
  uint32_t last_uptime = 0;
  for (int i = 0; i < 5000; ++i) {  // t = 0 .. 4.999 s: control step, then the frames due now
    if (i % 100 == 0) r.command(1.0, 1.0);
    const double duty = r.mc.control_step(r.now_us, r.motor.encoder(4096), 2.0, 24.0, 30.0);
    CanFrame out[8];
    const int n = r.mc.poll_tx(r.now_us, out, 8);
    for (int k = 0; k < n; ++k) {
      pc::DecodedFrame f;
      ASSERT_EQ(d.decode(out[k], f), pc::Reject::None);
      EXPECT_EQ(out[k].timestamp_us, r.now_us);
      if (!count[out[k].id]++) first[out[k].id] = r.now_us;
      last[out[k].id] = r.now_us;
      if (f.kind == pc::FrameKind::Heartbeat) {
        EXPECT_EQ(f.heartbeat.node_id, pc::kNodeMcLeft);
        EXPECT_EQ(f.heartbeat.node_state, pc::kNodeStateOperational);
        last_uptime = f.heartbeat.uptime_s;
      }
    }
    r.motor.advance(duty, 1e-3);
    r.now_us += 1000;
  }
  const fw::MotorControllerConfig c;
  EXPECT_EQ(count[pc::kIdMcStatus1Left], 5000000 / c.status12_period_us);
  EXPECT_EQ(count[pc::kIdMcStatus2Left], 5000000 / c.status12_period_us);
  EXPECT_EQ(count[pc::kIdMcStatus3Left], 5000000 / c.status3_period_us);
  EXPECT_EQ(count[pc::kIdHeartbeatBase + pc::kNodeMcLeft], 5000000 / c.heartbeat_period_us);
  const uint32_t hb = pc::kIdHeartbeatBase + pc::kNodeMcLeft;
  EXPECT_EQ(last[hb] - first[hb], 4 * c.heartbeat_period_us);  // exactly 1 Hz
  EXPECT_EQ(last_uptime, 4u);
  EXPECT_EQ(count.count(pc::kIdMcStatus1Left + 1), 0u);  // never the other side's ids
  EXPECT_EQ(d.lost_frames(), 0u);
  EXPECT_EQ(d.rejected_total(), 0u);
}

TEST(MotorController, PollTxKeepsFramesThatDidNotFit) {
  Rig r;
  r.run(1, 1.0, 1.0);
  CanFrame out[8];
  // At boot everything is due (2 status12 + status3 + heartbeat) but only room for 1 at a time.
  int total = 0;
  for (int i = 0; i < 4; ++i) total += r.mc.poll_tx(r.now_us, out, 1 + (i > 0));
  EXPECT_EQ(total, 4);
}

TEST(MotorController, BadFramesAreIgnoredAndCounted) {
  Rig r;
  CanFrame f;
  ASSERT_TRUE(r.planner.encode(pc::MotorCommand{{5.0, 5.0}, true, 0}, f));
  CanFrame bad = f;
  bad.data[0] ^= 0x01;
  r.mc.on_can(bad);
  CanFrame short_frame = f;
  short_frame.dlc = 6;
  r.mc.on_can(short_frame);
  CanFrame status;
  ASSERT_TRUE(r.planner.encode(pc::ImuGyro{{0, 0, 0}}, status));
  r.mc.on_can(status);  // someone else's frame
  EXPECT_EQ(r.mc.commands_accepted(), 0u);
  EXPECT_EQ(r.mc.decoder().rejected(pc::Reject::BadChecksum), 1u);
  EXPECT_EQ(r.mc.decoder().rejected(pc::Reject::BadDlc), 1u);
  EXPECT_EQ(r.mc.ignored_frames(), 1u);
  r.run(10, 0, 0, false);
  EXPECT_EQ(r.mc.state(), pc::kStateDisabled);  // no valid command: not enabled
  r.mc.on_can(f);
  r.mc.on_can(f);  // duplicate
  EXPECT_EQ(r.mc.commands_accepted(), 1u);
  EXPECT_EQ(r.mc.decoder().rejected(pc::Reject::RepeatedCounter), 1u);
  r.run(1, 0, 0, false);
  EXPECT_EQ(r.mc.state(), pc::kStateEnabled);
}

TEST(MotorController, InvalidConfigFallsBackToDefaultsAndIsCounted) {
  fw::MotorControllerConfig c;
  c.pwm_limit = 2.0;
  c.speed_window = 0;
  c.control_period_us = 0;
  fw::MotorController mc(c);
  EXPECT_EQ(mc.config_errors(), 3u);
  EXPECT_DOUBLE_EQ(mc.config().pwm_limit, fw::MotorControllerConfig{}.pwm_limit);
}

TEST(MotorController, StepsDoNotAllocate) {
  Rig r;
  r.run(100, 5.0, 5.0);
  CanFrame out[8];
  polibot::core::AllocationScope scope;
  for (int i = 0; i < 2000; ++i) {
    r.run(1, 5.0, 5.0);  // on_can every 100 ms + control_step
    r.mc.poll_tx(r.now_us, out, 8);
  }
  EXPECT_EQ(scope.allocations(), 0u);
}

// Lockstep simulation needs byte-identical CAN output for identical inputs.
TEST(MotorController, SameInputsGiveIdenticalFrames) {
  auto run_once = [](std::vector<CanFrame>& frames) {
    Rig r;
    for (int i = 0; i < 1500; ++i) {
      r.run(1, i < 700 ? 4.0 : -2.0, 1.0);
      CanFrame out[8];
      const int n = r.mc.poll_tx(r.now_us, out, 8);
      frames.insert(frames.end(), out, out + n);
    }
  };
  std::vector<CanFrame> a, b;
  run_once(a);
  run_once(b);
  ASSERT_EQ(a.size(), b.size());
  ASSERT_GT(a.size(), 300u);
  for (size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i].id, b[i].id) << i;
    ASSERT_EQ(a[i].timestamp_us, b[i].timestamp_us) << i;
    ASSERT_EQ(0, std::memcmp(a[i].data, b[i].data, 8)) << i;
  }
}
