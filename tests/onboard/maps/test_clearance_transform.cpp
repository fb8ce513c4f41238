// maps::ClearanceTransform: the allocation-free exact distance transform the planner uses in its
// real-time step equals clearance_cells (OpenCV's exact transform) cell for cell, and allocates
// nothing after reserve().
#include <gtest/gtest.h>

#include <cstdint>
#include <random>
#include <vector>

#include "polibot/core/alloc_counter.hpp"
#include "polibot/maps/terrain_analysis.hpp"

namespace maps = polibot::maps;

namespace {
std::vector<uint8_t> random_obstacles(int rows, int cols, double density, uint32_t seed) {
  std::mt19937 rng(seed);
  std::bernoulli_distribution obstacle(density);
  std::vector<uint8_t> o(static_cast<size_t>(rows) * cols);
  for (auto& v : o) v = obstacle(rng) ? 1 : 0;
  return o;
}

void expect_equal_to_opencv(const std::vector<uint8_t>& o, int rows, int cols) {
  maps::ClearanceTransform t;
  t.reserve(rows, cols);
  std::vector<float> ours(o.size(), -1.0f);
  ASSERT_TRUE(t.compute(o.data(), rows, cols, ours.data()));
  const std::vector<float> ref = maps::clearance_cells(o, rows, cols);
  for (size_t i = 0; i < o.size(); ++i)
    ASSERT_EQ(ours[i], ref[i]) << rows << "x" << cols << " cell " << i;
}
}  // namespace

TEST(ClearanceTransform, EqualsOpenCvOnRandomGrids) {
  const int sizes[][2] = {{1, 1}, {1, 37}, {41, 1}, {17, 23}, {64, 64}, {97, 130}};
  const double densities[] = {0.0005, 0.01, 0.1, 0.4, 0.9};
  uint32_t seed = 1;
  for (const auto& s : sizes)
    for (double d : densities) expect_equal_to_opencv(random_obstacles(s[0], s[1], d, seed++), s[0], s[1]);
}

TEST(ClearanceTransform, NoObstacleAndAllObstacleGridsMatchOpenCv) {
  expect_equal_to_opencv(std::vector<uint8_t>(30 * 20, 0), 30, 20);
  expect_equal_to_opencv(std::vector<uint8_t>(30 * 20, 1), 30, 20);
  std::vector<uint8_t> corner(50 * 70, 0);
  corner[0] = 1;  // the farthest cell is sqrt(49^2 + 69^2) away
  expect_equal_to_opencv(corner, 50, 70);
}

TEST(ClearanceTransform, LargerThanTheReserveIsRefusedAndLeavesTheOutputAlone) {
  maps::ClearanceTransform t;
  t.reserve(10, 10);
  std::vector<uint8_t> o(11 * 10, 0);
  std::vector<float> out(o.size(), -1.0f);
  EXPECT_FALSE(t.compute(o.data(), 11, 10, out.data()));
  EXPECT_FALSE(t.compute(o.data(), 0, 10, out.data()));
  for (float v : out) EXPECT_EQ(v, -1.0f);
}

TEST(ClearanceTransform, ComputeDoesNotAllocate) {
  const int rows = 120, cols = 90;
  const auto o = random_obstacles(rows, cols, 0.05, 7);
  maps::ClearanceTransform t;
  t.reserve(rows, cols);
  std::vector<float> out(o.size());
  polibot::core::AllocationScope scope;
  const bool ok = t.compute(o.data(), rows, cols, out.data());
  const size_t allocations = scope.allocations();
  EXPECT_TRUE(ok);
  EXPECT_EQ(allocations, 0u);
}
