// mean_square_shares (issue 15): where a transient's RMS comes from, as the share of the mean
// square in each phase of an obstacle crossing (validate's phases[]).
#include <gtest/gtest.h>

#include <cmath>
#include <numeric>
#include <stdexcept>
#include <vector>

#include "polibot/sim/validation.hpp"

namespace polibot::sim {
namespace {

const std::vector<double> kEdges = {0.0, 1.0, 2.0, 3.0};

TEST(MeanSquareShares, ASpikeSitsInThePhaseOfItsPosition) {
  std::vector<double> x, s;
  for (int i = 0; i < 300; ++i) {
    x.push_back(i * 0.01);
    s.push_back(i == 150 ? 5.0 : 0.0);  // one spike at x = 1.5
  }
  const std::vector<double> sh = mean_square_shares(x, s, kEdges);
  ASSERT_EQ(sh.size(), 3u);
  EXPECT_GT(sh[1], 0.95);
  EXPECT_LT(sh[0], 0.03);
  EXPECT_LT(sh[2], 0.03);
}

TEST(MeanSquareShares, SharesOfACoveredSignalSumToOne) {
  std::vector<double> x, s;
  for (int i = 0; i < 300; ++i) {
    x.push_back(i * 0.01);
    s.push_back(std::sin(0.37 * i) + (i > 200 ? 2.0 : 0.0));
  }
  const std::vector<double> sh = mean_square_shares(x, s, kEdges);
  EXPECT_NEAR(std::accumulate(sh.begin(), sh.end(), 0.0), 1.0, 1e-12);
}

TEST(MeanSquareShares, SamplesOutsideTheEdgesCountInNoPhase) {
  const std::vector<double> x = {-1.0, 0.5, 1.5, 9.0};
  const std::vector<double> s = {10.0, 0.0, 0.0, -10.0};  // mean 0: the two outside carry it all
  const std::vector<double> sh = mean_square_shares(x, s, kEdges);
  EXPECT_DOUBLE_EQ(sh[0] + sh[1] + sh[2], 0.0);
}

TEST(MeanSquareShares, AFlatOrEmptySignalHasNoShares) {
  EXPECT_EQ(mean_square_shares({0.5, 1.5}, {2.0, 2.0}, kEdges), std::vector<double>(3, 0.0));
  EXPECT_EQ(mean_square_shares({}, {}, kEdges), std::vector<double>(3, 0.0));
}

TEST(MeanSquareShares, PositionsAndSamplesOfDifferentLengthsAreRefused) {
  EXPECT_THROW(mean_square_shares({0.5}, {1.0, 2.0}, kEdges), std::invalid_argument);
}

}  // namespace
}  // namespace polibot::sim
