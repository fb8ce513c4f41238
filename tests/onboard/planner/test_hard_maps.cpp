// Planner completeness on hard maps (issue 20): dense uniform random obstacle fields (20-45 %,
// several seeds), perfect mazes with 1-cell corridors and a rough DTM whose obstacles come from the
// slope rule, all generated here. Every query must end in a path that keeps the traversability
// rule (clearance >= 1 cell from obstacle centres along the whole polyline, never in an obstacle or
// over the slope limit) or in NO_PATH, and NO_PATH must agree with an independent 8-connected
// Dijkstra search under the same rule.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

#include "polibot/maps/hard_maps.hpp"
#include "polibot/planner/grid_search.hpp"
#include "polibot/planner/hapf.hpp"
#include "polibot/planner/traversability.hpp"

namespace pp = polibot::planner;
namespace maps = polibot::maps;

namespace {
class NoSinkage : public pp::SinkageModel {
 public:
  double sinkage_m(double, double, int) const override { return 0.0; }
};

struct Tally {
  int paths = 0, no_path = 0;
  int by_method[4] = {0, 0, 0, 0};
};

// Checks one plan against the independent search and the rule; returns false after a failure.
void check_query(const pp::PlanningGrid& g, const pp::GlobalPlan& plan, const double st[2],
                 const double gl[2], double max_slope, const std::string& what, Tally* tally) {
  const auto ref = pp::dijkstra_8(g.obstacle, g.rows, g.cols, g.row_of(st[1]), g.col_of(st[0]),
                                  g.row_of(gl[1]), g.col_of(gl[0]));
  if (!ref.found) {
    ASSERT_EQ(plan.status, pp::PlanStatus::kNoPath) << what << ": " << plan.detail;
    ++tally->no_path;
    return;
  }
  ASSERT_EQ(plan.status, pp::PlanStatus::kOk) << what << ": " << plan.detail;
  const auto* best = plan.best_path();
  ASSERT_NE(best, nullptr) << what;
  ++tally->paths;
  ++tally->by_method[static_cast<int>(best->method)];
  const auto& p = best->points;
  ASSERT_GE(p.size(), 2u) << what;
  EXPECT_NEAR(p.front()[0], st[0], 1e-9) << what;
  EXPECT_NEAR(p.front()[1], st[1], 1e-9) << what;
  EXPECT_NEAR(p.back()[0], gl[0], 1e-9) << what;
  EXPECT_NEAR(p.back()[1], gl[1], 1e-9) << what;
  // Along the whole polyline (samples 0.01 cell apart): inside free cells, within the slope limit,
  // >= 1 cell from every obstacle centre (the tracer samples at <= 0.05 cell: the chord between
  // two of its samples sags by < 0.0004 cell).
  double min_clear = 1e9, worst_slope = 0;
  for (size_t i = 0; i + 1 < p.size(); ++i) {
    const double x0 = p[i][0] / g.resolution_m, y0 = p[i][1] / g.resolution_m;
    const double x1 = p[i + 1][0] / g.resolution_m, y1 = p[i + 1][1] / g.resolution_m;
    const int n = std::max(1, static_cast<int>(std::ceil(std::hypot(x1 - x0, y1 - y0) / 0.01)));
    for (int q = 0; q <= n; ++q) {
      const double x = x0 + (x1 - x0) * q / n, y = y0 + (y1 - y0) * q / n;
      const int r = static_cast<int>(std::floor(y)), c = static_cast<int>(std::floor(x));
      ASSERT_FALSE(g.blocked(r, c)) << what << ": point " << i << " in an obstacle";
      worst_slope = std::max(worst_slope, static_cast<double>(g.sl[g.index(r, c)]));
      min_clear = std::min(min_clear, g.clearance_at(x, y, 2.0));
    }
  }
  EXPECT_GE(min_clear, 1.0 - 1e-3) << what;
  EXPECT_LE(worst_slope, max_slope) << what;
  // Never shorter than the optimal 8-connected path allows for an any-angle path (≥ 0.92×).
  EXPECT_GE(best->metrics.length_m / g.resolution_m, 0.92 * ref.length_cells - 2.0) << what;
}

void run_queries(const pp::PlanningGrid& g, int n_queries, uint64_t seed, double max_slope,
                 const std::string& what, Tally* tally) {
  pp::GlobalPlanner planner(g.rows, g.cols);
  NoSinkage sink;
  const auto queries = maps::random_queries(g.obstacle, g.rows, g.cols, n_queries, seed);
  for (size_t k = 0; k < queries.size(); ++k) {
    const auto& q = queries[k];
    const double st[2] = {(q[1] + 0.5) * g.resolution_m, (q[0] + 0.5) * g.resolution_m};
    const double gl[2] = {(q[3] + 0.5) * g.resolution_m, (q[2] + 0.5) * g.resolution_m};
    const auto plan = planner.plan(g, st, gl, {}, sink);
    check_query(g, plan, st, gl, max_slope, what + " query " + std::to_string(k), tally);
    if (::testing::Test::HasFatalFailure()) return;
  }
}
}  // namespace

// 20, 30, 40, 45 % obstacles (around the percolation threshold of the 4-neighbour lattice, ~41 %
// obstacles, the components turn into thin fractal clusters), three seeds each.
TEST(HardMaps, DenseRandomFieldsEndInAPathOrAVerifiedNoPath) {
  Tally t;
  for (double density : {0.20, 0.30, 0.40, 0.45})
    for (uint64_t seed : {1u, 2u, 3u}) {
      const auto obs = maps::random_obstacle_map(80, 80, density, seed);
      const auto g = pp::make_planning_grid(obs, 80, 80, 1.0);
      run_queries(g, 8, 100 + seed, 0.0,
                  "random " + std::to_string(density) + " seed " + std::to_string(seed), &t);
      if (HasFatalFailure()) return;
    }
  // Both outcomes occur (the denser fields split into many components).
  EXPECT_GT(t.paths, 0);
  EXPECT_GT(t.no_path, 0);
  std::printf("random fields: %d paths (streamline %d, descent %d, grid-path %d), %d NO_PATH\n",
              t.paths, t.by_method[0], t.by_method[1], t.by_method[2], t.no_path);
}

TEST(HardMaps, MazesWithOneCellCorridorsAreAlwaysSolved) {
  Tally t;
  for (uint64_t seed : {1u, 2u, 3u}) {
    const auto obs = maps::maze_map(61, 61, seed);
    const auto g = pp::make_planning_grid(obs, 61, 61, 1.0);
    run_queries(g, 6, 200 + seed, 0.0, "maze seed " + std::to_string(seed), &t);
    if (HasFatalFailure()) return;
  }
  EXPECT_EQ(t.no_path, 0);  // a perfect maze is connected
  std::printf("mazes: %d paths (streamline %d, descent %d, grid-path %d)\n", t.paths,
              t.by_method[0], t.by_method[1], t.by_method[2]);
}

// Rough terrain: the obstacles are cells steeper than α = 20° (Eq. 3.47), so the path check covers
// the slope limit too.
TEST(HardMaps, RoughTerrainPathsStayUnderTheSlopeLimit) {
  const int n = 80;
  maps::Dtm d;
  d.rows = d.cols = n;
  d.resolution_m = 1.0;
  d.height_m.assign(n * n, 0.f);
  d.known.assign(n * n, 1);
  d.material.assign(n * n, -1);
  std::mt19937_64 rng(7);
  auto u = [&]() { return static_cast<double>(rng() >> 11) * 0x1.0p-53; };
  for (int b = 0; b < 220; ++b) {  // random bumps and pits, 1.5-4 m wide
    const double cx = u() * n, cy = u() * n, w = 1.5 + 2.5 * u(), h = (u() - 0.4) * 3.0;
    for (int r = 0; r < n; ++r)
      for (int c = 0; c < n; ++c) {
        const double q =
            ((c + 0.5 - cx) * (c + 0.5 - cx) + (r + 0.5 - cy) * (r + 0.5 - cy)) / (w * w);
        if (q < 9) d.height_m[r * n + c] += static_cast<float>(h * std::exp(-q));
      }
  }
  const double alpha = 20.0 * M_PI / 180.0;
  const auto g = pp::make_planning_grid(d, 1, alpha);
  size_t n_obs = 0;
  for (auto o : g.obstacle) n_obs += o;
  ASSERT_GT(n_obs, g.obstacle.size() / 10);  // a hard map, not open ground
  Tally t;
  run_queries(g, 12, 300, std::tan(alpha), "rough terrain", &t);
  EXPECT_GT(t.paths, 0);
}

TEST(HardMaps, NoPathAnswersCountTheStartComponent) {
  // Two rooms split by a full wall: NO_PATH, and the detail names the rule.
  std::vector<uint8_t> obs(40 * 40, 0);
  for (int r = 0; r < 40; ++r) obs[r * 40 + 20] = 1;
  const auto g = pp::make_planning_grid(obs, 40, 40, 1.0);
  pp::GlobalPlanner planner(40, 40);
  NoSinkage sink;
  const double st[2] = {5.5, 5.5}, gl[2] = {35.5, 35.5};
  const auto plan = planner.plan(g, st, gl, {}, sink);
  EXPECT_EQ(plan.status, pp::PlanStatus::kNoPath);
  EXPECT_EQ(plan.component_cells, 40 * 20);
  EXPECT_NE(plan.detail.find("corner cutting"), std::string::npos) << plan.detail;
}
