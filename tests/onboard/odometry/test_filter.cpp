#include <gtest/gtest.h>

#include <cmath>

#include "test_util.hpp"

using namespace polibot;
using namespace polibot::odometry;
using namespace polibot::odometry::testing;

namespace {
struct Outputs {
  core::RecordingSink lcm;
  core::RecordingCanSink can;
  core::NodeOutputs out{lcm, can};
};
}  // namespace

TEST(OdometryFilter, DebugStraightNoSlip) {
  OdometryNode node(default_config());
  Outputs o;
  const SynthRun run = synth_tracks({{7, 0, 0, 0, 0}, {40, 0.3, 0, 0, 0}});
  run_node(node, run, o.out, {}, [&](size_t k, const TruthSample& t) {
    if (((k >= 690 && k < 830 && k % 10 == 0) || k % 1000 == 0) && node.filter().initialized()) {
      const auto& x = node.filter().state();
      std::printf("t %.1f true x %.3f v %.3f | x %.3f v %.3f a %.3f S %.3f %.3f pitch %.4f bax %.4f sdS %.3f sdv %.4f sda %.3f\n",
                  t.t_us * 1e-6, t.x, t.v, x[kX], x[kV], x[kA], x[kSlipL], x[kSlipR], x[kPitch], x[kBax], std::sqrt(node.filter().covariance()(kSlipL,kSlipL)), std::sqrt(node.filter().covariance()(kV,kV)), std::sqrt(node.filter().covariance()(kA,kA)));
    }
  });
}
