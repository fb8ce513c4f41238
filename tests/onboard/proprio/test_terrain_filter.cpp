// Temporal (HMM forward) filter over window decisions.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "polibot/proprio/terrain_filter.hpp"

using namespace polibot::proprio;

TEST(TerrainFilter, FirstDecisionPassesAndAnIsolatedErrorIsSmoothedOut) {
  TerrainFilter f(4, TerrainFilterConfig{});
  EXPECT_EQ(f.filtered_class(), -1);
  EXPECT_EQ(f.update(2), 2);
  for (int i = 0; i < 5; ++i) EXPECT_EQ(f.update(2), 2);
  EXPECT_EQ(f.update(0), 2);  // one wrong window
  EXPECT_EQ(f.update(2), 2);
  EXPECT_GT(f.probability(), 0.9);
  double sum = 0;
  for (int i = 0; i < 4; ++i) sum += f.belief()[i];
  EXPECT_NEAR(sum, 1.0, 1e-12);
}

TEST(TerrainFilter, APersistentChangeIsFollowedWithinAFewWindows) {
  TerrainFilter f(3, TerrainFilterConfig{});
  for (int i = 0; i < 50; ++i) f.update(0);
  int lag = 0;
  while (f.update(1) != 1) ++lag;
  EXPECT_LE(lag, 2);
  EXPECT_GE(lag, 1);  // but not on the first contrary window
}

TEST(TerrainFilter, UnknownWindowsRelaxTheBeliefTowardsUniform) {
  TerrainFilter f(2, TerrainFilterConfig{0.1, 0.9});
  for (int i = 0; i < 10; ++i) f.update(1);
  const double p0 = f.probability();
  f.update(-1);
  EXPECT_EQ(f.filtered_class(), 1);
  EXPECT_LT(f.probability(), p0);
  for (int i = 0; i < 500; ++i) f.update(-1);
  EXPECT_EQ(f.filtered_class(), -1);  // no information left
  f.reset();
  EXPECT_EQ(f.update(-1), -1);
}

TEST(TerrainFilter, BadParametersAreRefused) {
  EXPECT_THROW(TerrainFilter(1, TerrainFilterConfig{}), std::invalid_argument);
  EXPECT_THROW(TerrainFilter(9, TerrainFilterConfig{}), std::invalid_argument);
  EXPECT_THROW(TerrainFilter(4, TerrainFilterConfig{0.0, 0.8}), std::invalid_argument);
  EXPECT_THROW(TerrainFilter(4, TerrainFilterConfig{0.05, 0.2}), std::invalid_argument);
  EXPECT_THROW(TerrainFilter(4, TerrainFilterConfig{0.05, 1.0}), std::invalid_argument);
}
