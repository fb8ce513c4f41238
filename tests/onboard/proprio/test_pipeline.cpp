#include <gtest/gtest.h>

#include <random>

#include "polibot/core/alloc_counter.hpp"
#include "polibot/proprio/pipeline.hpp"
#include "test_util.hpp"

using namespace polibot::proprio;
using polibot::proprio::testing::one_feature_model;

namespace {
constexpr int kAzMean = kAz * kNumMoments;  // S8M1

SignalInputs sample(double az, std::mt19937_64& rng) {
  std::normal_distribution<double> n(0, 0.05);
  SignalInputs in;
  in.fx_n = 20 + n(rng);
  in.fz_n = 240 + n(rng);
  in.td_nm = 8 + n(rng);
  in.current_a = 5 + n(rng);
  in.pwm = 0.3;
  in.bus_v = 24;
  in.speed_rad_s[0] = 1 + n(rng);
  in.speed_rad_s[1] = 1 + n(rng);
  in.accel_m_s2[2] = az + n(rng);
  in.inputs = kAllInputs;
  return in;
}

struct Run {
  std::vector<WindowReport> reports;
};

// Classes at a_z mean 9.0, 9.5, 10.0 (z = 0, 1, 2 with mean 9, scale 0.5).
Model az_model() { return one_feature_model(kAzMean, {"paved", "gravel", "sand"}, 9.0f, 0.5f); }
}  // namespace

TEST(Pipeline, WarmupThenClassifiesEveryHop) {
  const Model m = az_model();
  TerrainPipeline p(PipelineConfig{}, &m);
  std::mt19937_64 rng(1);
  WindowReport r;
  std::vector<WindowReport> reports;
  for (int i = 0; i < 500; ++i)
    if (p.push(sample(9.5, rng), kAllInputs, i * 10000, r)) reports.push_back(r);
  ASSERT_EQ(reports.size(), 5u);
  EXPECT_EQ(reports[0].result.reason, Reason::kWarmup);
  EXPECT_EQ(reports[0].result.class_id, kClassUnknown);
  for (size_t i = 1; i < reports.size(); ++i) {
    EXPECT_EQ(reports[i].result.reason, Reason::kOk);
    EXPECT_EQ(reports[i].result.class_id, 1);
    EXPECT_EQ(reports[i].result.difficulty, kDifficultyMedium);
    EXPECT_EQ(reports[i].n_samples, 200);
  }
  EXPECT_EQ(reports[1].start_us, 0);
  EXPECT_EQ(reports[1].end_us, 199 * 10000);
}

TEST(Pipeline, MissingSensorGivesUnknown) {
  const Model m = az_model();
  TerrainPipeline p(PipelineConfig{}, &m);
  std::mt19937_64 rng(2);
  WindowReport r;
  for (int i = 0; i < 300; ++i) {
    SignalInputs in = sample(9.0, rng);
    in.inputs &= ~kInAccel;
    p.push(in, kAllInputs & ~kInAccel, i * 10000, r);
  }
  EXPECT_EQ(r.result.reason, Reason::kMissingSensor);
  EXPECT_EQ(r.result.class_id, kClassUnknown);
  EXPECT_NE(std::string(r.result.reason_detail).find("IMU accel"), std::string::npos);
}

TEST(Pipeline, StaleSensorInsideTheWindowGivesUnknownUntilItLeaves) {
  const Model m = az_model();
  TerrainPipeline p(PipelineConfig{}, &m);
  std::mt19937_64 rng(3);
  WindowReport r;
  std::vector<WindowReport> reports;
  for (int i = 0; i < 700; ++i) {
    SignalInputs in = sample(10.0, rng);
    if (i == 250) in.inputs &= ~kInAccel;  // one stale sample
    if (p.push(in, kAllInputs, i * 10000, r)) reports.push_back(r);
  }
  // windows ending at 299 and 399 contain sample 250; 499+ do not.
  EXPECT_EQ(reports[1].result.class_id, 2);
  EXPECT_EQ(reports[2].result.reason, Reason::kStaleSensor);
  EXPECT_EQ(reports[3].result.reason, Reason::kStaleSensor);
  EXPECT_EQ(reports[4].result.reason, Reason::kOk);
  EXPECT_EQ(reports[4].result.class_id, 2);
}

TEST(Pipeline, NotMovingGivesUnknown) {
  const Model m = az_model();
  TerrainPipeline p(PipelineConfig{}, &m);
  std::mt19937_64 rng(4);
  WindowReport r;
  for (int i = 0; i < 300; ++i) {
    SignalInputs in = sample(9.0, rng);
    in.speed_rad_s[0] = in.speed_rad_s[1] = 0;
    p.push(in, kAllInputs, i * 10000, r);
  }
  EXPECT_EQ(r.result.reason, Reason::kNotMoving);
  EXPECT_EQ(r.result.class_id, kClassUnknown);
}

TEST(Pipeline, OutOfRangeSampleGivesUnknown) {
  const Model m = az_model();
  TerrainPipeline p(PipelineConfig{}, &m);
  std::mt19937_64 rng(5);
  WindowReport r;
  for (int i = 0; i < 300; ++i) {
    SignalInputs in = sample(9.0, rng);
    if (i == 280) in.fz_n = 0;  // lifted wheel
    p.push(in, kAllInputs, i * 10000, r);
  }
  EXPECT_EQ(r.result.reason, Reason::kOutOfRange);
  EXPECT_EQ(r.result.class_id, kClassUnknown);
}

TEST(Pipeline, NoModelReportsFeaturesWithReasonNoModel) {
  PipelineConfig c;
  TerrainPipeline p(c, nullptr);
  std::mt19937_64 rng(6);
  WindowReport r;
  for (int i = 0; i < 200; ++i) p.push(sample(9.3, rng), kAllInputs, i * 10000, r);
  EXPECT_EQ(r.result.reason, Reason::kNoModel);
  EXPECT_NEAR(r.features[kAzMean], 9.3, 0.02);
  EXPECT_EQ(r.signal_mask, (1u << kNumSignals) - 1);
}

TEST(Pipeline, IncompatibleModelIsRefusedAtConstruction) {
  const Model m = one_feature_model(kAzMean, {"a", "b"}, 0.f, 1.f, /*window=*/150);
  EXPECT_THROW(TerrainPipeline(PipelineConfig{}, &m), ModelError);
}

TEST(Pipeline, SteadyStatePushAllocatesNothing) {
  const Model m = az_model();
  TerrainPipeline p(PipelineConfig{}, &m);
  std::mt19937_64 rng(7);
  std::vector<SignalInputs> ins;
  for (int i = 0; i < 1000; ++i) ins.push_back(sample(9.0 + (i / 300) * 0.5, rng));
  WindowReport r;
  int reports = 0;
  polibot::core::AllocationScope scope;
  for (int i = 0; i < 1000; ++i) reports += p.push(ins[i], kAllInputs, i * 10000, r);
  EXPECT_EQ(scope.allocations(), 0u);
  EXPECT_EQ(reports, 10);
}

TEST(Pipeline, FewStaleSamplesAreToleratedWithTheLastValueHeld) {
  const Model m = az_model();
  PipelineConfig c;
  c.max_stale_samples = 10;
  TerrainPipeline p(c, &m);
  std::mt19937_64 rng(8);
  WindowReport r;
  std::vector<WindowReport> reports;
  for (int i = 0; i < 400; ++i) {
    SignalInputs in = sample(10.0, rng);
    if (i >= 250 && i < 255) in.inputs &= ~kInAccel;  // 5 stale samples: values held by the sampler
    if (p.push(in, kAllInputs, i * 10000, r)) reports.push_back(r);
  }
  EXPECT_EQ(reports[2].stale_samples, 5);
  EXPECT_EQ(reports[2].result.reason, Reason::kOk);
  EXPECT_EQ(reports[2].result.class_id, 2);
  EXPECT_NEAR(reports[2].features[kAzMean], 10.0, 0.02);  // held, not zeroed
  EXPECT_TRUE(reports[2].signal_mask & (1u << kAz));
}
