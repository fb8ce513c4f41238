// Synthetic Mars terrain: determinism, start/goal distance, feasibility, the blocked straight line.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "polibot/maps/mars_terrain.hpp"
#include "polibot/maps/terrain_analysis.hpp"

namespace maps = polibot::maps;

namespace {
maps::MarsTerrainParams small_params(uint64_t seed) {
  maps::MarsTerrainParams p;
  p.seed = seed;
  p.size_m = 120.0;
  p.resolution_m = 0.5;
  p.min_start_goal_m = 70.0;
  p.max_start_goal_m = 100.0;
  p.blocking_crater_radius_m = 14.0;
  return p;
}
}  // namespace

TEST(MarsTerrain, SameSeedGivesIdenticalMap) {
  const auto a = maps::generate_mars_scenario(small_params(7));
  const auto b = maps::generate_mars_scenario(small_params(7));
  ASSERT_EQ(a.dtm.height_m.size(), b.dtm.height_m.size());
  EXPECT_EQ(std::memcmp(a.dtm.height_m.data(), b.dtm.height_m.data(), a.dtm.height_m.size() * 4),
            0);
  EXPECT_EQ(a.dtm.material, b.dtm.material);
  EXPECT_EQ(a.start_m[0], b.start_m[0]);
  EXPECT_EQ(a.goal_m[1], b.goal_m[1]);
}

TEST(MarsTerrain, DifferentSeedsDiffer) {
  const auto a = maps::generate_mars_scenario(small_params(7));
  const auto b = maps::generate_mars_scenario(small_params(8));
  EXPECT_NE(std::memcmp(a.dtm.height_m.data(), b.dtm.height_m.data(), a.dtm.height_m.size() * 4),
            0);
}

TEST(MarsTerrain, DefaultDemoMapMeetsItsContract) {
  const maps::MarsTerrainParams p;
  const auto t = maps::generate_mars_scenario(p);
  EXPECT_EQ(t.dtm.rows, static_cast<int>(std::lround(p.size_m / p.resolution_m)));
  EXPECT_DOUBLE_EQ(t.dtm.resolution_m, p.resolution_m);
  const double d = std::hypot(t.goal_m[0] - t.start_m[0], t.goal_m[1] - t.start_m[1]);
  EXPECT_GE(d, p.min_start_goal_m);
  EXPECT_LE(d, p.max_start_goal_m);
  const auto slope = maps::compute_slope(t.dtm);
  const auto obs = maps::obstacle_map(t.dtm, slope, p.max_safe_slope_deg * M_PI / 180.0);
  std::vector<int32_t> labels;
  maps::label_components(obs, t.dtm.rows, t.dtm.cols, &labels);
  const auto& m = t.dtm;
  const int ls = labels[m.index(m.row_of(t.start_m[1]), m.col_of(t.start_m[0]))];
  const int lg = labels[m.index(m.row_of(t.goal_m[1]), m.col_of(t.goal_m[0]))];
  EXPECT_GE(ls, 0);
  EXPECT_EQ(ls, lg);
  // The straight segment crosses at least one obstacle cell.
  int blocked = 0;
  for (int i = 0; i <= 2000; ++i) {
    const double s = i / 2000.0;
    const int c = m.col_of(t.start_m[0] + s * (t.goal_m[0] - t.start_m[0]));
    const int r = m.row_of(t.start_m[1] + s * (t.goal_m[1] - t.start_m[1]));
    blocked += obs[m.index(r, c)];
  }
  EXPECT_GT(blocked, 0);
  // All three materials are present, nothing is unknown.
  int count[3] = {0, 0, 0};
  for (auto mat : m.material) {
    ASSERT_GE(mat, 0);
    ASSERT_LE(mat, 2);
    ++count[mat];
  }
  for (int k = 0; k < 3; ++k) EXPECT_GT(count[k], 0);
}

TEST(MarsTerrain, ImpossibleDistanceRangeThrows) {
  auto p = small_params(3);
  p.min_start_goal_m = 500.0;
  p.max_start_goal_m = 600.0;
  p.max_attempts = 3;
  EXPECT_THROW(maps::generate_mars_scenario(p), std::runtime_error);
}
