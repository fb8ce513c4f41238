#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "polibot/proprio/windowed_moments.hpp"

using namespace polibot::proprio;

namespace {
// Two-pass reference, independent of the class.
void reference(const std::vector<double>& x, double out[4]) {
  double mean = 0;
  for (double v : x) mean += v;
  mean /= x.size();
  double m2 = 0, m3 = 0, m4 = 0;
  for (double v : x) {
    const double d = v - mean;
    m2 += d * d;
    m3 += d * d * d;
    m4 += d * d * d * d;
  }
  m2 /= x.size();
  m3 /= x.size();
  m4 /= x.size();
  out[0] = mean;
  out[1] = std::sqrt(m2);
  out[2] = m3 / std::pow(m2, 1.5);
  out[3] = m4 / (m2 * m2);
}
}  // namespace

TEST(WindowedMoments, MatchesTwoPassReferenceOnEveryWindow) {
  const int n = 50;
  WindowedMoments wm(2, n);
  std::mt19937_64 rng(7);
  std::gamma_distribution<double> g(2.0, 1.5);  // skewed
  std::vector<double> a, b;
  for (int i = 0; i < 2000; ++i) {
    const double x[2] = {g(rng), 1e5 + 0.01 * g(rng)};  // second: large offset, tiny spread
    wm.push(x);
    a.push_back(x[0]);
    b.push_back(x[1]);
    if (i + 1 < n) continue;
    std::vector<double> wa(a.end() - n, a.end()), wb(b.end() - n, b.end());
    double got[4], ref[4];
    reference(wa, ref);
    wm.moments(0, got);
    for (int k = 0; k < 4; ++k) EXPECT_NEAR(got[k], ref[k], 1e-9 * (1 + std::fabs(ref[k]))) << i;
    reference(wb, ref);
    wm.moments(1, got);
    EXPECT_NEAR(got[0], ref[0], 1e-9 * std::fabs(ref[0]));
    EXPECT_NEAR(got[1], ref[1], 1e-6 * ref[1]) << i;  // sigma
    EXPECT_NEAR(got[2], ref[2], 1e-5 * (1 + std::fabs(ref[2]))) << i;
    EXPECT_NEAR(got[3], ref[3], 1e-5 * ref[3]) << i;
  }
}

TEST(WindowedMoments, DriftStaysBoundedOverALongRun) {
  const int n = 200;
  WindowedMoments wm(1, n);
  std::mt19937_64 rng(11);
  std::normal_distribution<double> g(0, 1);
  for (int i = 0; i < 1000000; ++i) {
    const double x = 500.0 * std::sin(i * 1e-3) + g(rng);  // slowly wandering level
    wm.push(&x);
  }
  double got[4], ref[4];
  wm.moments(0, got);
  wm.moments_from_scratch(0, ref);
  for (int k = 0; k < 4; ++k) EXPECT_NEAR(got[k], ref[k], 1e-8 * (1 + std::fabs(ref[k]))) << k;
}

TEST(WindowedMoments, KnownDistributionMoments) {
  // Symmetric two-point distribution: mean 0, sigma 1, skewness 0, kurtosis 1.
  WindowedMoments wm(1, 100);
  for (int i = 0; i < 1000; ++i) {
    const double x = (i % 2) ? 1.0 : -1.0;
    wm.push(&x);
  }
  double m[4];
  wm.moments(0, m);
  EXPECT_NEAR(m[0], 0.0, 1e-12);
  EXPECT_NEAR(m[1], 1.0, 1e-12);
  EXPECT_NEAR(m[2], 0.0, 1e-9);
  EXPECT_NEAR(m[3], 1.0, 1e-9);
}

TEST(WindowedMoments, ConstantSignalHasZeroSigmaAndDefinedHigherMoments) {
  WindowedMoments wm(1, 20);
  for (int i = 0; i < 73; ++i) {
    const double x = 24.37;
    wm.push(&x);
  }
  double m[4];
  wm.moments(0, m);
  EXPECT_DOUBLE_EQ(m[0], 24.37);
  EXPECT_EQ(m[1], 0.0);
  EXPECT_EQ(m[2], 0.0);
  EXPECT_EQ(m[3], 0.0);
}

TEST(WindowedMoments, PartialWindowUsesOnlyTheSamplesSeen) {
  WindowedMoments wm(1, 10);
  for (double x : {1.0, 2.0, 3.0}) wm.push(&x);
  EXPECT_EQ(wm.count(), 3);
  double m[4];
  wm.moments(0, m);
  EXPECT_DOUBLE_EQ(m[0], 2.0);
  EXPECT_NEAR(m[1], std::sqrt(2.0 / 3.0), 1e-14);
}

TEST(WindowedMoments, RejectsDegenerateSizes) {
  EXPECT_THROW(WindowedMoments(0, 10), std::invalid_argument);
  EXPECT_THROW(WindowedMoments(3, 1), std::invalid_argument);
}
