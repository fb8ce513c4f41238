// Cross-check with an independent decoder: the C++ encoder writes a candump log of many frames of
// every type with varied values (seeded), tools/can/cantools_crosscheck.py decodes it with cantools
// + firmware/can/polibot.dbc (log read by python-can), and every physical value must agree with the
// C++ decoder within half an LSB; the Python CRC and counter must agree too.
#include <gtest/gtest.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "polibot/can/polibot_codec.hpp"
#include "polibot/can_bus/can_transport.hpp"

namespace pc = polibot::can;
namespace pb = polibot::can_bus;

namespace {

// Physical values of one decoded frame keyed by DBC signal name (from the C++ decoder).
std::map<std::string, double> cpp_signals(const pc::DecodedFrame& d) {
  switch (d.kind) {
    case pc::FrameKind::MotorCommand:
      return {{"SpeedTargetLeft", d.motor_command.speed_target_rad_s[0]},
              {"SpeedTargetRight", d.motor_command.speed_target_rad_s[1]},
              {"Enable", d.motor_command.enable ? 1.0 : 0.0},
              {"Mode", d.motor_command.mode}};
    case pc::FrameKind::MotorStatus1:
      return {{"EncoderCount", d.status1.encoder_count},
              {"MotorSpeed", d.status1.motor_speed_rad_s}};
    case pc::FrameKind::MotorStatus2:
      return {{"Current", d.status2.current_a},
              {"PwmDuty", d.status2.pwm_duty},
              {"BusVoltage", d.status2.bus_voltage_v}};
    case pc::FrameKind::MotorStatus3:
      return {{"Temperature", d.status3.temperature_c},
              {"Faults", d.status3.faults},
              {"State", d.status3.state}};
    case pc::FrameKind::ImuAccel:
      return {{"AccelX", d.accel.accel_m_s2[0]},
              {"AccelY", d.accel.accel_m_s2[1]},
              {"AccelZ", d.accel.accel_m_s2[2]}};
    case pc::FrameKind::ImuGyro:
      return {{"GyroX", d.gyro.gyro_rad_s[0]},
              {"GyroY", d.gyro.gyro_rad_s[1]},
              {"GyroZ", d.gyro.gyro_rad_s[2]}};
    case pc::FrameKind::LoadCell:
      return {{"AxleForceX", d.load_cell.axle_force_x_n},
              {"AxleForceZ", d.load_cell.axle_force_z_n},
              {"DriveTorque", d.load_cell.drive_torque_nm}};
    case pc::FrameKind::Heartbeat:
      return {{"NodeId", d.heartbeat.node_id},
              {"NodeState", d.heartbeat.node_state},
              {"UptimeS", static_cast<double>(d.heartbeat.uptime_s)}};
  }
  return {};
}

double scale_of(uint32_t id, const std::string& signal) {
  const pc::FrameSpec* f = pc::find_frame(id);
  for (int i = 0; f && i < f->signal_count; ++i) {
    if (signal == f->signals[i].name) return f->signals[i].scale;
  }
  return NAN;
}

// Seeded frames of every type, values spread over each signal's full DBC range (incl. the limits).
std::vector<pc::CanFrame> make_frames(int rounds) {
  std::mt19937_64 rng(20261212);
  auto u = [&](double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(rng);
  };
  auto pick = [&](int hi) {
    return static_cast<int>(std::uniform_int_distribution<int>(0, hi)(rng));
  };
  pc::Encoder e;
  std::vector<pc::CanFrame> out;
  int64_t t = 1765500000000000;
  auto push = [&](bool ok, pc::CanFrame& f) {
    EXPECT_TRUE(ok);
    f.timestamp_us = t += 137;
    out.push_back(f);
  };
  namespace L = pc::limits;
  for (int r = 0; r < rounds; ++r) {
    const double edge = (r % 10 == 0) ? 1.0 : u(-1.0, 1.0);  // every 10th round at the limits
    pc::CanFrame f;
    push(e.encode(pc::MotorCommand{{edge * L::kSpeedTargetRadS, u(-20, 20)},
                                   pick(1) == 1,
                                   static_cast<uint8_t>(pick(1))},
                  f),
         f);
    for (pc::Side s : {pc::Side::Left, pc::Side::Right}) {
      const int32_t count =
          static_cast<int32_t>(std::uniform_int_distribution<int64_t>(INT32_MIN, INT32_MAX)(rng));
      push(e.encode(pc::MotorStatus1{s, r == 0 ? INT32_MIN : count, edge * L::kMotorSpeedRadS}, f),
           f);
      push(e.encode(pc::MotorStatus2{s, u(-100, 100), edge * -1.0, r % 10 == 0 ? 60.0 : u(0, 60)},
                    f),
           f);
      push(e.encode(pc::MotorStatus3{s, r % 10 == 0 ? -40.0 : std::round(u(-40, 200)),
                                     static_cast<uint8_t>(pick(31)), static_cast<uint8_t>(pick(2))},
                    f),
           f);
    }
    push(e.encode(pc::ImuAccel{{u(-32.768, 32.767), edge * L::kAccelM_S2, u(-32.768, 32.767)}}, f),
         f);
    push(e.encode(pc::ImuGyro{{u(-3.2768, 3.2767), u(-3.2768, 3.2767), edge * -3.2768}}, f), f);
    push(e.encode(pc::LoadCell{u(-3276.8, 3276.7), edge * -3276.8, u(-327.68, 327.67)}, f), f);
    if (r % 5 == 0) {
      const uint32_t up = r == 0 ? 4294967295u : static_cast<uint32_t>(rng());
      push(e.encode(
               pc::Heartbeat{static_cast<uint8_t>(1 + pick(4)), static_cast<uint8_t>(pick(2)), up},
               f),
           f);
    }
  }
  return out;
}

}  // namespace

TEST(CantoolsCrosscheck, CantoolsDecodesOurLogToTheSamePhysicalValues) {
  const std::string base = testing::TempDir() + "polibot_crosscheck_" + std::to_string(getpid());
  const std::string log = base + ".log", json = base + ".json";
  const std::vector<pc::CanFrame> frames = make_frames(300);
  ASSERT_GT(frames.size(), 3000u);
  {
    pb::CandumpLogWriter w(log, "vcan0");
    for (const auto& f : frames) ASSERT_TRUE(w.write(f));
  }
  const std::string cmd = std::string(POLIBOT_PYTHON3) +
                          " " POLIBOT_SOURCE_DIR
                          "/tools/can/cantools_crosscheck.py --dbc " POLIBOT_DBC_FILE " --out " +
                          json + " " + log;
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  const YAML::Node root = YAML::LoadFile(json);  // JSON is YAML: yaml-cpp parses it
  const YAML::Node py = root["frames"];
  ASSERT_EQ(py.size(), frames.size());

  pc::Decoder decoder;
  size_t values = 0, expected_values = 0;
  for (size_t i = 0; i < frames.size(); ++i) {
    pc::DecodedFrame d;
    ASSERT_EQ(decoder.decode(frames[i], d), pc::Reject::None) << "frame " << i;
    const YAML::Node p = py[i];
    ASSERT_EQ(p["id"].as<uint32_t>(), frames[i].id) << i;
    EXPECT_EQ(p["name"].as<std::string>(), pc::find_frame(frames[i].id)->name) << i;
    EXPECT_TRUE(p["crc_ok"].as<bool>()) << "python CRC disagrees, frame " << i;
    EXPECT_EQ(p["counter"].as<int>(), d.counter) << i;
    EXPECT_NEAR(p["timestamp"].as<double>(), frames[i].timestamp_us * 1e-6, 1e-6) << i;
    const auto ours = cpp_signals(d);
    expected_values += pc::find_frame(frames[i].id)->signal_count - 2;  // all but Counter, Checksum
    EXPECT_EQ(p["signals"].size(), ours.size()) << i;
    for (const auto& [name, value] : ours) {
      ASSERT_TRUE(p["signals"][name]) << "cantools lacks " << name << " in frame " << i;
      const double theirs = p["signals"][name].as<double>();
      EXPECT_NEAR(theirs, value, 0.5 * scale_of(frames[i].id, name))
          << pc::find_frame(frames[i].id)->name << "." << name << " frame " << i;
      ++values;
    }
  }
  EXPECT_EQ(values, expected_values);  // every payload signal of every frame compared
  EXPECT_EQ(decoder.lost_frames(), 0u);
  std::remove(log.c_str());
  std::remove(json.c_str());
}
