#pragma once
// Synthetic rover CAN traffic for tests: the frames the motor controllers, the IMU and the load
// cell would send at 100 Hz while driving over a sequence of materials, encoded with the project
// codec, plus POLIBOT_SIM_TRUTH ground truth. Terrain signatures are invented but separable:
// vibration level, rolling resistance (current, torque, F_x) and slip differ by material. Seeded,
// deterministic.
#include <cmath>
#include <fstream>
#include <lcm/lcm-cpp.hpp>
#include <polibot/sim_ground_truth_t.hpp>
#include <random>
#include <string>
#include <vector>

#include "polibot/can/polibot_codec.hpp"
#include "polibot/msgs/channels.hpp"

namespace polibot::proprio::testing {

struct Segment {
  int material;  // MATERIAL_*
  double seconds;
};

struct SynthLog {
  std::vector<can::CanFrame> frames;      // time-ordered
  std::vector<sim_ground_truth_t> truth;  // 100 Hz
};

inline SynthLog synth_drive(const std::vector<Segment>& segments, double speed_m_s, uint64_t seed,
                            int64_t t0_us = 1'000'000'000) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n(0, 1);
  can::Encoder enc;
  SynthLog log;
  int64_t tick = 0;
  // per material: vibration sd (m/s^2), current A, torque N*m, Fx N, slip
  const double vib[3] = {0.15, 0.7, 0.35}, cur[3] = {3.0, 4.5, 7.0}, trq[3] = {3.0, 4.5, 8.0},
               fxm[3] = {15, 25, 45}, slip[3] = {0.01, 0.04, 0.12};
  for (const Segment& s : segments) {
    const int m = s.material;
    const int ticks = static_cast<int>(s.seconds * 100);
    for (int k = 0; k < ticks; ++k, ++tick) {
      const int64_t t = t0_us + tick * 10000;
      const double w_sprocket = speed_m_s / 0.1;
      auto stamp = [&](can::CanFrame f, int order) {
        f.timestamp_us = t + 50 * order;  // bus order within the tick
        log.frames.push_back(f);
      };
      can::CanFrame f;
      for (int side = 0; side < 2; ++side) {
        can::MotorStatus1 s1{
            side ? can::Side::Right : can::Side::Left, static_cast<int32_t>(tick * 3),
            30 * w_sprocket * (1 + (side ? -1 : 1) * slip[m] * (0.5 + 0.2 * n(rng)))};
        if (enc.encode(s1, f)) stamp(f, side);
        can::MotorStatus2 s2{side ? can::Side::Right : can::Side::Left,
                             cur[m] + 0.3 * vib[m] * n(rng), 0.2 + 0.02 * cur[m] + 0.005 * n(rng),
                             24.0 + 0.05 * n(rng)};
        if (enc.encode(s2, f)) stamp(f, 2 + side);
        if (tick % 10 == 0) {
          can::MotorStatus3 s3{side ? can::Side::Right : can::Side::Left, 35.0, 0,
                               can::kStateEnabled};
          if (enc.encode(s3, f)) stamp(f, 4 + side);
        }
      }
      can::ImuAccel a{
          {0.05 * n(rng) * (1 + vib[m]), vib[m] * 0.6 * n(rng), 9.81 + vib[m] * n(rng)}};
      if (enc.encode(a, f)) stamp(f, 6);
      can::ImuGyro g{{0.2 * vib[m] * n(rng), 0.15 * vib[m] * n(rng), 0.05 * vib[m] * n(rng)}};
      if (enc.encode(g, f)) stamp(f, 7);
      can::LoadCell lc{fxm[m] + 3 * vib[m] * n(rng), 240 + 40 * vib[m] * n(rng),
                       trq[m] + 0.5 * n(rng)};
      if (enc.encode(lc, f)) stamp(f, 8);
      sim_ground_truth_t gt{};
      gt.utime = t;
      gt.material[0] = gt.material[1] = static_cast<int8_t>(m);
      gt.slip[0] = gt.slip[1] = slip[m];
      log.truth.push_back(gt);
    }
  }
  return log;
}

inline void write_candump(const std::vector<can::CanFrame>& frames, const std::string& path) {
  std::ofstream out(path);
  char buf[96];
  for (const can::CanFrame& f : frames) {
    int n = std::snprintf(buf, sizeof buf, "(%lld.%06lld) vcan0 %03X#",
                          static_cast<long long>(f.timestamp_us / 1000000),
                          static_cast<long long>(f.timestamp_us % 1000000), f.id);
    for (int i = 0; i < f.dlc; ++i) n += std::snprintf(buf + n, sizeof buf - n, "%02X", f.data[i]);
    out << buf << "\n";
  }
}

inline void write_truth_log(const std::vector<sim_ground_truth_t>& truth, const std::string& path) {
  lcm::LogFile log(path, "w");
  std::vector<uint8_t> buf;
  int64_t n = 0;
  for (const sim_ground_truth_t& m : truth) {
    buf.resize(m.getEncodedSize());
    m.encode(buf.data(), 0, static_cast<int>(buf.size()));
    lcm::LogEvent ev;
    ev.eventnum = n++;
    ev.timestamp = m.utime;
    ev.channel = msgs::kSimTruth;
    ev.datalen = static_cast<int32_t>(buf.size());
    ev.data = buf.data();
    log.writeEvent(&ev);
  }
}

}  // namespace polibot::proprio::testing
