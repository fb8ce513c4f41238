// Spectral features: FFT result = direct DFT reference; known spectra; streaming pipeline at the
// hop = from-scratch reference on the same samples (the online/offline identity, as for the
// moments); no allocation in the steady state with a model that uses them.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "polibot/core/alloc_counter.hpp"
#include "polibot/proprio/pipeline.hpp"
#include "polibot/proprio/spectral_features.hpp"
#include "test_util.hpp"

using namespace polibot::proprio;

namespace {
constexpr double kPi = 3.14159265358979323846;

void expect_close(const double* got, const double* ref, const char* what) {
  for (int j = 0; j < kNumSpectral; ++j)
    EXPECT_NEAR(got[j], ref[j], 1e-9 * (1 + std::fabs(ref[j]))) << what << " F" << j + 1;
}

int feature(int signal, int j) { return kNumMomentFeatures + signal * kNumSpectral + j; }
}  // namespace

TEST(SpectralFeatures, FftMatchesTheDirectDftForAnyWindowLength) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> n(0, 1);
  for (int len : {200, 100, 85, 64, 7}) {
    std::vector<double> x(len);
    for (int i = 0; i < len; ++i) x[i] = 5 + std::sin(0.3 * i) + 0.5 * n(rng);
    SpectralFeatures sf(len);
    double got[kNumSpectral], ref[kNumSpectral];
    sf.compute(x.data(), got);
    spectral_features_reference(x.data(), len, ref);
    expect_close(got, ref, "window");
  }
}

TEST(SpectralFeatures, SineLandsInItsBandWithItsCentroidAndCrossings) {
  // 200 samples at 100 Hz (f_N = 50 Hz), 20 Hz sine: band 4 (12.5..25 Hz), centroid ~ 0.4 f_N,
  // 2 x 20 crossings per second -> ZCR ~ 40 / 99 per sample pair.
  const int n = 200;
  std::vector<double> x(n);
  for (int i = 0; i < n; ++i) x[i] = 3 + 2 * std::sin(2 * kPi * 20 * i / 100.0 + 0.1);
  SpectralFeatures sf(n);
  double f[kNumSpectral];
  sf.compute(x.data(), f);
  for (int b = 0; b < 5; ++b) {
    if (b != 3) {
      EXPECT_LT(f[b], f[3] - 3) << "band " << b + 1;  // > 1000x less power
    }
  }
  EXPECT_NEAR(f[5], 0.4, 0.01);
  EXPECT_NEAR(f[6], 0.4, 0.011);
  EXPECT_NEAR(f[7], 80.0 / 199, 0.02);
}

TEST(SpectralFeatures, ConstantWindowHasNoShape) {
  std::vector<double> x(100, 9.81);
  SpectralFeatures sf(100);
  double f[kNumSpectral];
  sf.compute(x.data(), f);
  for (int b = 0; b < 5; ++b) EXPECT_DOUBLE_EQ(f[b], std::log10(1e-12));
  EXPECT_EQ(f[5], 0.0);
  EXPECT_EQ(f[6], 0.0);
  EXPECT_EQ(f[7], 0.0);
  EXPECT_THROW(SpectralFeatures(3), std::invalid_argument);
}

TEST(SpectralFeatures, StreamingPipelineEqualsFromScratchOnEveryHop) {
  PipelineConfig cfg;  // 200-sample window, 100-sample hop
  TerrainPipeline pipe(cfg, nullptr);
  std::mt19937_64 rng(5);
  std::normal_distribution<double> n(0, 1);
  std::vector<std::vector<double>> history(kNumSignals);
  WindowReport rep;
  int hops = 0;
  for (int i = 0; i < 2000; ++i) {
    SignalInputs in;
    in.fx_n = 20 + 3 * n(rng);
    in.fz_n = 240 + 10 * std::sin(0.05 * i) + n(rng);
    in.td_nm = 8 + n(rng);
    in.current_a = 5 + 0.5 * n(rng);
    in.pwm = 0.3 + 0.01 * n(rng);
    in.bus_v = 24;
    in.speed_rad_s[0] = 1 + 0.1 * n(rng);
    in.speed_rad_s[1] = 1 + 0.1 * n(rng);
    for (int a = 0; a < 3; ++a) {
      in.accel_m_s2[a] = (a == 2 ? 9.8 : 0) + std::sin(0.7 * i + a) + 0.2 * n(rng);
      in.gyro_rad_s[a] = 0.1 * std::sin(1.9 * i + a) + 0.01 * n(rng);
    }
    in.inputs = kAllInputs;
    const bool hop = pipe.push(in, kAllInputs, i * 10000, rep);
    for (int s = 0; s < kNumSignals; ++s) history[s].push_back(pipe.last_signals()[s]);
    if (!hop || rep.data_reason == Reason::kWarmup) continue;
    ASSERT_EQ(rep.data_reason, Reason::kOk) << rep.data_detail;
    ++hops;
    for (int s = 0; s < kNumSignals; ++s) {
      const std::vector<double> w(history[s].end() - cfg.window_samples, history[s].end());
      double ref[kNumSpectral];
      spectral_features_reference(w.data(), cfg.window_samples, ref);
      expect_close(&rep.features[feature(s, 0)], ref, signal_info(s).id);
    }
  }
  EXPECT_EQ(hops, 19);
}

TEST(SpectralFeatures, PipelineWithASpectralModelAllocatesNothing) {
  Model m = polibot::proprio::testing::one_feature_model(feature(kAz, 3),
                                                         {"paved", "gravel", "sand"}, -2.f, 1.f);
  m.spectral_def_crc = spectral_definition_crc();
  TerrainPipeline p(PipelineConfig{}, &m);
  std::mt19937_64 rng(7);
  std::normal_distribution<double> n(0, 0.05);
  std::vector<SignalInputs> ins(1000);
  for (int i = 0; i < 1000; ++i) {
    SignalInputs& in = ins[i];
    in.fz_n = 240;
    in.speed_rad_s[0] = in.speed_rad_s[1] = 1;
    in.accel_m_s2[2] = 9.8 + n(rng);
    in.inputs = kAllInputs;
  }
  WindowReport r;
  int classified = 0;
  polibot::core::AllocationScope scope;
  for (int i = 0; i < 1000; ++i)
    if (p.push(ins[i], kAllInputs, i * 10000, r)) classified += r.result.class_id >= 0;
  EXPECT_EQ(scope.allocations(), 0u);
  EXPECT_EQ(classified, 9);
}
