#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "polibot/core/lcm_sinks.hpp"
#include "polibot/core/node.hpp"
#include "polibot/msgs/channels.hpp"
#include "polibot/odometry/odometry_node.hpp"
#include "synthetic_tracks.hpp"

namespace polibot::odometry::testing {

const std::string kDefaultParams = POLIBOT_SOURCE_DIR "/onboard/odometry/params/odometry.yaml";

inline OdometryConfig default_config() { return load_odometry_params(kDefaultParams); }

// A sink that keeps nothing (the allocation test must not count the recorder's vectors).
class NullSink final : public core::MessageSink {
 public:
  void publish_raw(const char*, const uint8_t*, int, int64_t) override { ++count; }
  int64_t count = 0;
};
class NullCanSink final : public core::CanSink {
 public:
  bool send(const can::CanFrame&) override { return true; }
};

inline pose_fix_t make_fix(int64_t t, double x, double y, double sigma, bool with_yaw = false,
                           double yaw = 0, double yaw_sigma = 0.01) {
  pose_fix_t f{};
  f.utime = t;
  f.position_m[0] = x;
  f.position_m[1] = y;
  f.has_yaw = with_yaw ? 1 : 0;
  f.yaw_rad = yaw;
  f.covariance[0][0] = f.covariance[1][1] = sigma * sigma;
  f.covariance[2][2] = with_yaw ? yaw_sigma * yaw_sigma : 1.0;
  f.source = pose_fix_t::SOURCE_SIMULATOR;
  return f;
}

inline void send_fix(OdometryNode& node, const pose_fix_t& f) {
  std::vector<uint8_t> b(f.getEncodedSize());
  f.encode(b.data(), 0, static_cast<int>(b.size()));
  node.on_lcm(msgs::kPoseFix, b.data(), static_cast<int>(b.size()), f.utime);
}

// Runs the node over a synthetic run like the live runner: frames with timestamp <= tick, then
// step(tick). The surveyed start (truth, 1 cm / 0.001 rad) is sent at the first tick; fix_every
// > 0 sends a truth fix (+ fix_noise, seeded) every fix_every ticks; `hook(k, truth)` may send
// more.
struct RunOptions {
  int fix_every = 0;
  double fix_noise = 0.5;
  uint64_t seed = 3;
};
template <class Hook>
void run_node(OdometryNode& node, const SynthRun& run, core::NodeOutputs& out, const RunOptions& o,
              Hook&& hook) {
  std::mt19937_64 rng(o.seed);
  std::normal_distribution<double> n(0, 1);
  size_t fi = 0;
  for (size_t k = 0; k < run.truth.size(); ++k) {
    const TruthSample& t = run.truth[k];
    const int64_t tick = t.t_us + 5000;
    while (fi < run.frames.size() && run.frames[fi].timestamp_us <= tick)
      node.on_can(run.frames[fi++]);
    if (!node.filter().initialized())
      send_fix(node, make_fix(tick, t.x, t.y, 0.01, true, t.yaw, 0.001));
    else if (o.fix_every > 0 && k % o.fix_every == 0)
      send_fix(node,
               make_fix(tick, t.x + o.fix_noise * n(rng), t.y + o.fix_noise * n(rng), o.fix_noise));
    hook(k, t);
    node.step(tick, out);
  }
}
inline void run_node(OdometryNode& node, const SynthRun& run, core::NodeOutputs& out,
                     const RunOptions& o = {}) {
  run_node(node, run, out, o, [](size_t, const TruthSample&) {});
}

}  // namespace polibot::odometry::testing
