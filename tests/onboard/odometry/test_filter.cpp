#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iterator>

#include "polibot/core/alloc_counter.hpp"
#include "polibot/msgs/channels.hpp"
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

bool all_finite(const pose_t& p) {
  bool ok = std::isfinite(p.position_std_m);
  for (int i = 0; i < 3; ++i)
    ok = ok && std::isfinite(p.position_m[i]) && std::isfinite(p.rpy_rad[i]) &&
         std::isfinite(p.velocity_m_s[i]) && std::isfinite(p.angular_velocity_rad_s[i]);
  for (int i = 0; i < 4; ++i) ok = ok && std::isfinite(p.orientation[i]);
  return ok;
}

// No POLIBOT_POSE yet, and the last POLIBOT_ODOMETRY says INITIALIZING with `why` in its detail.
void expect_initializing_without_pose(const Outputs& o, const char* why) {
  EXPECT_TRUE(o.lcm.decode_all<pose_t>(msgs::kPose).empty());
  const auto st = o.lcm.decode_all<odometry_state_t>(msgs::kOdometry);
  ASSERT_FALSE(st.empty());
  EXPECT_EQ(static_cast<int>(st.back().status), int{odometry_state_t::STATUS_INITIALIZING});
  EXPECT_NE(st.back().detail.find(why), std::string::npos) << st.back().detail;
}
}  // namespace

TEST(OdometryNode, DefaultParameterFileLoads) {
  const OdometryConfig c = default_config();
  EXPECT_EQ(c.rate_hz, 100);
  EXPECT_EQ(c.publish_every_steps, 2);
  EXPECT_GT(c.filter.geometry.track_gauge_m, 0.1);
}

TEST(OdometryNode, UnknownParameterIsAnErrorNamingTheKey) {
  std::string text;
  {
    std::ifstream in(kDefaultParams);
    text.assign(std::istreambuf_iterator<char>(in), {});
  }
  auto r = core::ParamReader::from_string(text + "\nbogus_key: 1\n", "inline");
  try {
    read_odometry_params(r);
    FAIL() << "no error";
  } catch (const core::ParamError& e) {
    EXPECT_NE(std::string(e.what()).find("bogus_key"), std::string::npos) << e.what();
  }
}

TEST(OdometryNode, NoPoseUntilAlignedAndInitialFix) {
  OdometryNode node(default_config());
  Outputs o;
  const SynthRun run = synth_tracks({{3, 0, 0, 0, 0}});  // 3 s < align_s
  run_node(node, run, o.out);
  expect_initializing_without_pose(o, "still");
}

TEST(OdometryFilter, StraightRunWithoutSlipTracksTruthAndCalibratesGyro) {
  OdometryNode node(default_config());
  Outputs o;
  SynthOptions so;
  so.gyro_bias_z = 0.003;
  const SynthRun run = synth_tracks({{7, 0, 0, 0, 0}, {60, 0.3, 0, 0, 0}}, so);
  run_node(node, run, o.out);
  const auto poses = o.lcm.decode_all<pose_t>(msgs::kPose);
  ASSERT_GT(poses.size(), 2000u);
  const TruthSample& t = run.truth.back();
  const double err = std::hypot(poses.back().position_m[0] - t.x, poses.back().position_m[1] - t.y);
  EXPECT_LT(err, 0.02 * t.distance) << "final error " << err << " m over " << t.distance << " m";
  EXPECT_NEAR(node.filter().state()[kBgz], so.gyro_bias_z, 3e-4);
  EXPECT_NEAR(node.filter().state()[kSlipL], 0.0, 0.03);
}

TEST(OdometryFilter, DifferentialSlipIsObservedFromTheGyroWithoutFixes) {
  OdometryNode node(default_config());
  Outputs o;
  // Straight (r = 0) with the right track slipping 20 % more than the left: plain encoder
  // odometry would turn, the gyro says it does not.
  const SynthRun run = synth_tracks({{7, 0, 0, 0, 0}, {30, 0.3, 0, 0.05, 0.25}});
  run_node(node, run, o.out);
  const auto& x = node.filter().state();
  EXPECT_NEAR(x[kSlipR] - x[kSlipL], 0.20, 0.03);
  const TruthSample& t = run.truth.back();
  EXPECT_LT(std::abs(wrap_angle(x[kYaw] - t.yaw)), 0.01);
  const double enc_yaw_err = std::abs(wrap_angle(node.encoder_pose().yaw_rad - t.yaw));
  EXPECT_GT(enc_yaw_err, 0.5) << "the baseline should be fooled by the slip";
}

TEST(OdometryFilter, CommonSlipConvergesWithFixesWhenThePriorIsOff) {
  OdometryConfig c = default_config();
  c.filter.slip_time_constant_s = 0.0;   // no pull towards 0: the fixes alone reveal the slip
  c.filter.common_slip_noise_m_s = 0.0;  // nor the common-mode prior
  OdometryNode node(c);
  Outputs o;
  const SynthRun run = synth_tracks({{7, 0, 0, 0, 0}, {80, 0.3, 0, 0.2, 0.2}});
  RunOptions ro;
  ro.fix_every = 100;  // 1 Hz
  ro.fix_noise = 0.5;
  double sum = 0;
  int n = 0;
  run_node(node, run, o.out, ro, [&](size_t k, const TruthSample&) {
    if (k + 2000 >= run.truth.size()) {  // last 20 s
      sum += 0.5 * (node.filter().state()[kSlipL] + node.filter().state()[kSlipR]);
      ++n;
    }
  });
  EXPECT_NEAR(sum / n, 0.2, 0.05);
}

TEST(OdometryFilter, FixOutliersAreGatedAndCountedNeverFused) {
  OdometryNode node(default_config());
  Outputs o;
  const SynthRun run = synth_tracks({{7, 0, 0, 0, 0}, {40, 0.3, 0.05, 0.05, 0.05}});
  std::mt19937_64 rng(9);
  std::normal_distribution<double> nd(0, 1);
  int outliers = 0, inliers = 0;
  run_node(node, run, o.out, {}, [&](size_t k, const TruthSample& t) {
    if (!node.filter().initialized() || k % 100 != 0) return;
    const bool outlier = (k / 100) % 4 == 0;
    const double off = outlier ? 15.0 : 0.0;
    send_fix(node, make_fix(t.t_us + 5000, t.x + off + 0.3 * nd(rng), t.y + 0.3 * nd(rng), 0.3));
    (outlier ? outliers : inliers) += 1;
  });
  ASSERT_GT(outliers, 5);
  EXPECT_EQ(node.filter().fix_stats().gated, outliers);
  EXPECT_EQ(node.filter().fix_stats().fused, inliers);  // the surveyed start initialises, not fused
  const TruthSample& t = run.truth.back();
  EXPECT_LT(std::hypot(node.filter().state()[kX] - t.x, node.filter().state()[kY] - t.y), 0.5);
  core::Counter cs[64];
  const int nc = node.counters(cs, 64);
  bool found = false;
  for (int i = 0; i < nc; ++i)
    if (std::string(cs[i].name) == "fix_rejected_gate") {
      EXPECT_EQ(cs[i].value, outliers);
      found = true;
    }
  EXPECT_TRUE(found);
}

TEST(OdometryFilter, BadInputsAreRejectedAndTheStateStaysFinite) {
  SlipEkf ekf(default_config().filter);
  InitialState s;
  ekf.initialize(s);
  ASSERT_TRUE(ekf.initialized());
  const double nan_gyro[3] = {NAN, 0, 0}, huge_gyro[3] = {0, 0, 1e9}, ok_gyro[3] = {0, 0, 0};
  EXPECT_EQ(ekf.predict(0.01, nan_gyro), UpdateResult::BadInput);
  EXPECT_EQ(ekf.predict(0.01, huge_gyro), UpdateResult::BadInput);
  EXPECT_EQ(ekf.predict(-0.01, ok_gyro), UpdateResult::BadInput);
  EXPECT_EQ(ekf.predict(NAN, ok_gyro), UpdateResult::BadInput);
  EXPECT_EQ(ekf.update_tracks(INFINITY, 0.1, 0.0), UpdateResult::BadInput);
  const double nan_f[3] = {0, NAN, 9.8};
  EXPECT_EQ(ekf.update_accel(nan_f, 0.0, true), UpdateResult::BadInput);
  PoseFix f;
  f.x_m = NAN;
  f.covariance[0][0] = f.covariance[1][1] = 1;
  EXPECT_EQ(ekf.update_fix(f), UpdateResult::BadInput);
  f.x_m = 1;
  f.covariance[0][0] = -1;  // not positive definite
  EXPECT_EQ(ekf.update_fix(f), UpdateResult::BadInput);
  f.covariance[0][0] = 0.0;
  f.covariance[1][1] = 0.0;  // singular
  EXPECT_EQ(ekf.update_fix(f), UpdateResult::BadInput);
  EXPECT_TRUE(ekf.state().allFinite());
  EXPECT_TRUE(ekf.covariance().allFinite());
  EXPECT_EQ(ekf.predict(0.01, ok_gyro), UpdateResult::Fused);
}

TEST(OdometryNode, GarbageFramesAndBadFixesNeverReachThePose) {
  OdometryNode node(default_config());
  Outputs o;
  const SynthRun run = synth_tracks({{7, 0, 0, 0, 0}, {10, 0.3, 0.1, 0.1, 0.1}});
  std::mt19937_64 rng(5);
  int64_t garbage = 0;
  run_node(node, run, o.out, {}, [&](size_t k, const TruthSample& t) {
    can::CanFrame f{};
    f.id = 0x110;
    f.dlc = 8;
    for (auto& b : f.data) b = static_cast<uint8_t>(rng());
    f.timestamp_us = t.t_us + 4000;
    node.on_can(f);  // random payload: rejected (checksum) or at worst a plausible frame
    ++garbage;
    if (k % 50 == 0 && node.filter().initialized()) {
      pose_fix_t bad = make_fix(t.t_us, NAN, t.y, 0.5);
      send_fix(node, bad);
      pose_fix_t inf_cov = make_fix(t.t_us, t.x, t.y, 0.5);
      inf_cov.covariance[0][0] = INFINITY;
      send_fix(node, inf_cov);
      const uint8_t junk[5] = {1, 2, 3, 4, 5};
      node.on_lcm(msgs::kPoseFix, junk, 5, t.t_us);
    }
  });
  const auto poses = o.lcm.decode_all<pose_t>(msgs::kPose);
  ASSERT_FALSE(poses.empty());
  for (const pose_t& p : poses) ASSERT_TRUE(all_finite(p));
  core::Counter cs[64];
  const int nc = node.counters(cs, 64);
  int64_t rejected = 0, bad_fix = 0;
  for (int i = 0; i < nc; ++i) {
    if (std::string(cs[i].name) == "can_rx_rejected") rejected = cs[i].value;
    if (std::string(cs[i].name) == "fix_rejected_bad") bad_fix = cs[i].value;
  }
  EXPECT_GT(rejected, garbage * 9 / 10);
  EXPECT_GT(bad_fix, 0);
}

TEST(OdometryNode, StaleImuDegradesWithAReason) {
  OdometryNode node(default_config());
  Outputs o;
  const SynthRun run = synth_tracks({{7, 0, 0, 0, 0}, {5, 0.2, 0, 0, 0}});
  SynthRun no_imu = run;
  // Drop the IMU frames after 9 s.
  no_imu.frames.erase(std::remove_if(no_imu.frames.begin(), no_imu.frames.end(),
                                     [](const can::CanFrame& f) {
                                       return (f.id == 0x140 || f.id == 0x141) &&
                                              f.timestamp_us > 10'000'000;
                                     }),
                      no_imu.frames.end());
  run_node(node, no_imu, o.out);
  const auto st = o.lcm.decode_all<odometry_state_t>(msgs::kOdometry);
  ASSERT_FALSE(st.empty());
  EXPECT_EQ(static_cast<int>(st.back().status), int{odometry_state_t::STATUS_DEGRADED});
  EXPECT_NE(st.back().detail.find("IMU"), std::string::npos) << st.back().detail;
  for (const pose_t& p : o.lcm.decode_all<pose_t>(msgs::kPose)) ASSERT_TRUE(all_finite(p));
  // Issue 16 (a CAN node silent): the health says so too, with the reason and the counter.
  ASSERT_NE(node.health_problem(), nullptr);
  EXPECT_NE(std::string(node.health_problem()).find("STALE_SENSOR: stale IMU"), std::string::npos)
      << node.health_problem();
  core::Counter cs[64];
  const int nc = node.counters(cs, 64);
  int64_t stale_imu = -1;
  for (int i = 0; i < nc; ++i)
    if (std::string(cs[i].name) == "stale_imu_steps") stale_imu = cs[i].value;
  EXPECT_GT(stale_imu, 100);
}

TEST(OdometryNode, SteadyStateStepDoesNotAllocate) {
  OdometryNode node(default_config());
  NullSink lcm;
  NullCanSink can_sink;
  core::NodeOutputs out{lcm, can_sink};
  const SynthRun run = synth_tracks({{7, 0, 0, 0, 0}, {20, 0.3, 0.1, 0.1, 0.2}});
  std::vector<uint8_t> fix_bytes;
  {
    const pose_fix_t f = make_fix(0, 10, 20, 0.5);
    fix_bytes.resize(f.getEncodedSize());
    f.encode(fix_bytes.data(), 0, static_cast<int>(fix_bytes.size()));
  }
  const size_t warm = 1000;  // 10 s: aligned, initialised, driving
  uint64_t allocs = 0;
  size_t fi = 0;
  for (size_t k = 0; k < run.truth.size(); ++k) {
    const TruthSample& t = run.truth[k];
    const int64_t tick = t.t_us + 5000;
    core::AllocationScope scope;
    while (fi < run.frames.size() && run.frames[fi].timestamp_us <= tick)
      node.on_can(run.frames[fi++]);
    if (!node.filter().initialized())
      send_fix(node, make_fix(tick, t.x, t.y, 0.01, true, t.yaw, 0.001));
    else if (k % 100 == 0)
      node.on_lcm(msgs::kPoseFix, fix_bytes.data(), static_cast<int>(fix_bytes.size()), tick);
    node.step(tick, out);
    if (k >= warm) allocs += scope.allocations();
  }
  ASSERT_TRUE(node.filter().initialized());
  EXPECT_GT(lcm.count, 1000);
  EXPECT_EQ(allocs, 0u);
}

namespace {
// The run with a GNSS-like start: every fix until the filter is up carries no yaw.
void run_with_fixes_without_yaw(OdometryNode& node, const SynthRun& run, core::NodeOutputs& out) {
  for (size_t k = 0, fi = 0; k < run.truth.size(); ++k) {
    const TruthSample& t = run.truth[k];
    const int64_t tick = t.t_us + 5000;
    while (fi < run.frames.size() && run.frames[fi].timestamp_us <= tick)
      node.on_can(run.frames[fi++]);
    if (k % 100 == 0) send_fix(node, make_fix(tick, t.x, t.y, 0.5));
    node.step(tick, out);
  }
}
}  // namespace

// A fix without yaw must not start the filter on a guessed heading (it took yaw_rad 0 with
// σ 0.01 and drove off the wrong way): it waits for a fix with yaw and says so.
TEST(OdometryNode, FirstFixWithoutYawWaitsForAHeadingAndSaysSo) {
  OdometryNode node(default_config());
  Outputs o;
  const SynthRun run = synth_tracks({{8, 0, 0, 0, 0}});  // still, aligned after align_s
  run_with_fixes_without_yaw(node, run, o.out);
  EXPECT_FALSE(node.filter().initialized());
  expect_initializing_without_pose(o, "no yaw");
}

TEST(OdometryNode, FirstFixWithoutYawTakesTheParamsHeadingWhenConfigured) {
  OdometryConfig c = default_config();
  c.initial_yaw_from_params = true;
  OdometryNode node(c);
  Outputs o;
  const SynthRun run = synth_tracks({{8, 0, 0, 0, 0}});
  run_with_fixes_without_yaw(node, run, o.out);
  EXPECT_TRUE(node.filter().initialized());
  EXPECT_FALSE(o.lcm.decode_all<pose_t>(msgs::kPose).empty());
}
