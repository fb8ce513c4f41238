#pragma once
// Synthetic tracked-rover CAN traffic with KNOWN slip, for the odometry tests: a planar rover on
// flat ground follows segments of (forward speed v_x, yaw rate r, slips S_l, S_r); the track
// speeds the motor controllers report follow Eqs. 3.68-3.71 solved for u = (v_x -/+ r B/2)/(1 - S).
// Encoder counts integrate u exactly; MotorSpeed carries u with the CAN resolution; the IMU reports
// (v_x', r v_x, g) and (0, 0, r) with seeded noise and a constant gyro bias. 100 Hz, project codec.
#include <cmath>
#include <random>
#include <vector>

#include "polibot/can/polibot_codec.hpp"

namespace polibot::odometry::testing {

struct Segment {
  double seconds;
  double v_m_s;    // target forward speed (ramped at accel_limit)
  double r_rad_s;  // yaw rate
  double slip_l, slip_r;
};

struct TruthSample {
  int64_t t_us;
  double x, y, yaw, v, r, slip[2], distance;
};

struct SynthRun {
  std::vector<can::CanFrame> frames;  // time-ordered
  std::vector<TruthSample> truth;     // one per 10 ms tick
};

struct SynthOptions {
  uint64_t seed = 1;
  double gyro_bias_z = 0.002, gyro_noise = 0.002, accel_noise = 0.03;
  double accel_limit = 0.3;
  double start_x = 10, start_y = 20, start_yaw = 0.3;
  double gauge_m = 0.615, sprocket_r = 0.1, gear = 30, counts_per_rev = 4096;
  int64_t t0_us = 1'000'000;
};

inline SynthRun synth_tracks(const std::vector<Segment>& segments, const SynthOptions& o = {}) {
  std::mt19937_64 rng(o.seed);
  std::normal_distribution<double> n(0, 1);
  can::Encoder enc;
  SynthRun run;
  double x = o.start_x, y = o.start_y, yaw = o.start_yaw, v = 0, dist = 0;
  double counts[2] = {0, 0};
  int64_t tick = 0;
  const double dt = 0.01, g = 9.81;
  for (const Segment& s : segments) {
    const int ticks = static_cast<int>(std::lround(s.seconds * 100));
    for (int k = 0; k < ticks; ++k, ++tick) {
      const int64_t t = o.t0_us + tick * 10000;
      const double v_prev = v;
      const double dv = std::clamp(s.v_m_s - v, -o.accel_limit * dt, o.accel_limit * dt);
      v += dv;
      const double r = s.r_rad_s;
      const double a = (v - v_prev) / dt;
      const double u[2] = {(v - r * o.gauge_m / 2) / (1 - s.slip_l),
                           (v + r * o.gauge_m / 2) / (1 - s.slip_r)};
      const double mid = yaw + 0.5 * r * dt;
      x += v * dt * std::cos(mid);
      y += v * dt * std::sin(mid);
      yaw = std::remainder(yaw + r * dt, 2 * M_PI);
      dist += std::abs(v) * dt;
      auto stamp = [&](can::CanFrame f, int order) {
        f.timestamp_us = t + 50 * order;
        run.frames.push_back(f);
      };
      can::CanFrame f;
      for (int side = 0; side < 2; ++side) {
        counts[side] += u[side] * dt / (2 * M_PI * o.sprocket_r) * o.gear * o.counts_per_rev;
        const double w_motor = u[side] / o.sprocket_r * o.gear;
        can::MotorStatus1 s1{side ? can::Side::Right : can::Side::Left,
                             static_cast<int32_t>(std::llround(counts[side])), w_motor};
        if (enc.encode(s1, f)) stamp(f, side);
      }
      can::ImuAccel ia{
          {a + o.accel_noise * n(rng), r * v + o.accel_noise * n(rng), g + o.accel_noise * n(rng)}};
      if (enc.encode(ia, f)) stamp(f, 2);
      can::ImuGyro ig{{o.gyro_noise * n(rng), o.gyro_noise * n(rng),
                       r + o.gyro_bias_z + o.gyro_noise * n(rng)}};
      if (enc.encode(ig, f)) stamp(f, 3);
      run.truth.push_back({t, x, y, yaw, v, r, {s.slip_l, s.slip_r}, dist});
    }
  }
  return run;
}

}  // namespace polibot::odometry::testing
