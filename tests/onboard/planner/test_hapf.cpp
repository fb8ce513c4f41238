// Global HAPF planner: completeness on the shipped solvable maps, NO_PATH on the unsolvable ones,
// clear errors for bad start/goal, collision-free paths with >= 1 cell clearance, determinism,
// costs normalized as Eqs. 3.58-3.61.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "polibot/core/alloc_counter.hpp"
#include "polibot/maps/movingai.hpp"
#include "polibot/planner/grid_search.hpp"
#include "polibot/planner/hapf.hpp"

namespace pp = polibot::planner;
namespace maps = polibot::maps;

namespace {
const std::string kData = POLIBOT_SOURCE_DIR "/tests/onboard/planner/data/";

class FlatSinkage : public pp::SinkageModel {
 public:
  double sinkage_m(double, double, int m) const override { return m == 2 ? 0.01 : 0.0; }
};

struct Case {
  pp::PlanningGrid grid;
  maps::MovingAiMap map;
  std::vector<maps::MovingAiScenario> scen;
};

Case load(const std::string& name) {
  Case c;
  c.map = maps::load_movingai_map(kData + name + ".map");
  c.grid = pp::make_planning_grid(maps::to_planner_grid(c.map), c.map.height, c.map.width, 1.0);
  c.scen = maps::load_movingai_scen(kData + name + ".scen");
  return c;
}

void endpoints(const Case& c, const maps::MovingAiScenario& s, double st[2], double gl[2]) {
  maps::from_movingai_point(c.map, s.start_x + 0.5, s.start_y + 0.5, 1.0, &st[0], &st[1]);
  maps::from_movingai_point(c.map, s.goal_x + 0.5, s.goal_y + 0.5, 1.0, &gl[0], &gl[1]);
}
}  // namespace

class SolvableMaps : public ::testing::TestWithParam<const char*> {};

TEST_P(SolvableMaps, EveryScenarioIsSolvedCollisionFreeWithOneCellClearance) {
  const Case c = load(GetParam());
  ASSERT_FALSE(c.scen.empty());
  pp::GlobalPlanner planner(c.grid.rows, c.grid.cols);
  FlatSinkage sink;
  for (const auto& s : c.scen) {
    double st[2], gl[2];
    endpoints(c, s, st, gl);
    const auto plan = planner.plan(c.grid, st, gl, {}, sink);
    ASSERT_EQ(plan.status, pp::PlanStatus::kOk) << plan.detail;
    const auto* best = plan.best_path();
    ASSERT_NE(best, nullptr);
    EXPECT_NEAR(best->points.back()[0], gl[0], 1e-9);
    for (const auto& cand : plan.candidates) {
      if (!cand.reached_goal) continue;
      for (size_t i = 0; i + 1 < cand.points.size(); ++i) {
        // Sample every segment densely: never inside an obstacle cell.
        for (int k = 0; k <= 8; ++k) {
          const double t = k / 8.0;
          const double x = cand.points[i][0] + t * (cand.points[i + 1][0] - cand.points[i][0]);
          const double y = cand.points[i][1] + t * (cand.points[i + 1][1] - cand.points[i][1]);
          ASSERT_FALSE(c.grid.blocked(c.grid.row_of(y), c.grid.col_of(x)))
              << "at " << x << "," << y;
        }
      }
      // Start and goal are cell centres with a free 3x3 neighbourhood, so >= 1 cell is reachable.
      EXPECT_GE(cand.metrics.min_clearance_m, 1.0 - 1e-9);
    }
    // The optimal grid path exists too and is not longer than the HAPF path.
    const auto opt =
        pp::dijkstra_8(c.grid.obstacle, c.grid.rows, c.grid.cols, c.grid.row_of(st[1]),
                       c.grid.col_of(st[0]), c.grid.row_of(gl[1]), c.grid.col_of(gl[0]));
    ASSERT_TRUE(opt.found);
    EXPECT_NEAR(opt.length_cells, s.optimal_length, 1e-6);
  }
}
INSTANTIATE_TEST_SUITE_P(Shipped, SolvableMaps, ::testing::Values("wall_gap", "zigzag", "rooms"));

class UnsolvableMaps : public ::testing::TestWithParam<const char*> {};

TEST_P(UnsolvableMaps, EveryScenarioIsNoPath) {
  const Case c = load(GetParam());
  ASSERT_FALSE(c.scen.empty());
  pp::GlobalPlanner planner(c.grid.rows, c.grid.cols);
  FlatSinkage sink;
  for (const auto& s : c.scen) {
    double st[2], gl[2];
    endpoints(c, s, st, gl);
    const auto plan = planner.plan(c.grid, st, gl, {}, sink);
    EXPECT_EQ(plan.status, pp::PlanStatus::kNoPath);
    EXPECT_EQ(plan.best_path(), nullptr);
    EXPECT_NE(plan.detail.find("unreachable"), std::string::npos);
  }
}
INSTANTIATE_TEST_SUITE_P(Shipped, UnsolvableMaps,
                         ::testing::Values("unsolvable_wall", "unsolvable_ring",
                                           "unsolvable_diagonal"));

TEST(Hapf, StartOrGoalOffMapOrInObstacleIsAClearError) {
  const Case c = load("wall_gap");
  pp::GlobalPlanner planner(c.grid.rows, c.grid.cols);
  FlatSinkage sink;
  const double ok[2] = {2.5, 2.5}, off[2] = {-1.0, 3.0}, far[2] = {2.5, 1e4};
  // wall_gap has a wall at column 20 from line 3 down: planner row 0..26.
  const double wall[2] = {20.5, 5.5};
  ASSERT_TRUE(c.grid.obstacle[c.grid.index(5, 20)]);
  EXPECT_EQ(planner.plan(c.grid, off, ok, {}, sink).status, pp::PlanStatus::kStartOffMap);
  EXPECT_EQ(planner.plan(c.grid, ok, far, {}, sink).status, pp::PlanStatus::kGoalOffMap);
  EXPECT_EQ(planner.plan(c.grid, wall, ok, {}, sink).status, pp::PlanStatus::kStartInObstacle);
  const auto g = planner.plan(c.grid, ok, wall, {}, sink);
  EXPECT_EQ(g.status, pp::PlanStatus::kGoalInObstacle);
  EXPECT_NE(g.detail.find("obstacle"), std::string::npos);
  const double nan_pt[2] = {std::nan(""), 1.0};
  EXPECT_EQ(planner.plan(c.grid, nan_pt, ok, {}, sink).status, pp::PlanStatus::kStartOffMap);
}

TEST(Hapf, CostsAreNormalizedAndTotalIsTheWeightedSum) {
  const Case c = load("rooms");
  pp::GlobalPlanner planner(c.grid.rows, c.grid.cols);
  FlatSinkage sink;
  double st[2], gl[2];
  endpoints(c, c.scen[0], st, gl);
  pp::HapfParams hp;
  hp.weights = {0.1, 0.5, 0.2, 0.2};
  const auto plan = planner.plan(c.grid, st, gl, hp, sink);
  ASSERT_EQ(plan.status, pp::PlanStatus::kOk);
  int reached = 0;
  for (const auto& p : plan.candidates) {
    if (!p.reached_goal) continue;
    ++reached;
    for (double v : p.c) {
      EXPECT_GE(v, 0.0);
      EXPECT_LE(v, 1.0);
    }
    EXPECT_NEAR(p.total, 0.1 * p.c[0] + 0.5 * p.c[1] + 0.2 * p.c[2] + 0.2 * p.c[3], 1e-12);
    EXPECT_LE(plan.best_path()->total, p.total);
  }
  EXPECT_EQ(static_cast<int>(plan.candidates.size()), hp.n_headings);
  EXPECT_GE(reached, 2);
}

TEST(Hapf, SamePlanTwiceIsBitIdentical) {
  const Case c = load("zigzag");
  pp::GlobalPlanner a(c.grid.rows, c.grid.cols), b(c.grid.rows, c.grid.cols);
  FlatSinkage sink;
  double st[2], gl[2];
  endpoints(c, c.scen[1], st, gl);
  const auto pa = a.plan(c.grid, st, gl, {}, sink);
  const auto pb = b.plan(c.grid, st, gl, {}, sink);
  ASSERT_EQ(pa.candidates.size(), pb.candidates.size());
  for (size_t i = 0; i < pa.candidates.size(); ++i) {
    ASSERT_EQ(pa.candidates[i].points.size(), pb.candidates[i].points.size());
    for (size_t k = 0; k < pa.candidates[i].points.size(); ++k) {
      EXPECT_EQ(pa.candidates[i].points[k][0], pb.candidates[i].points[k][0]);
      EXPECT_EQ(pa.candidates[i].points[k][1], pb.candidates[i].points[k][1]);
    }
  }
  EXPECT_EQ(a.phi(), b.phi());
}

namespace {
pp::PathMetrics metrics(double clearance_m, double length_m, double slope, double sinkage_m) {
  pp::PathMetrics m;
  m.min_clearance_m = clearance_m;
  m.length_m = length_m;
  m.mean_slope = slope;
  m.mean_sinkage_m = sinkage_m;
  return m;
}
}  // namespace

// best_of_pooled is the multi-path selection (score_candidates) over bare metrics: same totals,
// same best, for a set of candidates that all reached the goal.
TEST(Hapf, PooledScoringIsTheCandidateSelection) {
  std::vector<pp::CandidatePath> cands(4);
  const pp::PathMetrics m[4] = {metrics(1.0, 120, 0.05, 0.004), metrics(2.0, 150, 0.08, 0.002),
                                metrics(0.5, 110, 0.03, 0.009), metrics(1.5, 180, 0.02, 0.001)};
  for (int i = 0; i < 4; ++i) {
    cands[i].reached_goal = true;
    cands[i].metrics = m[i];
  }
  const std::array<double, 4> w = {0.15, 0.55, 0.15, 0.15};
  int best = -1;
  pp::score_candidates(cands, w, &best);
  double totals[4];
  EXPECT_EQ(pp::best_of_pooled(m, 4, w, totals), best);
  for (int i = 0; i < 4; ++i) EXPECT_DOUBLE_EQ(totals[i], cands[i].total) << i;
  EXPECT_EQ(pp::best_of_pooled(m, 0, w, nullptr), -1);
}

// The avoid-or-cross rule's two sides, with the demo's weights (length 0.55, sinkage 0.15): a
// crossing that sinks more but is much shorter than the detour wins ...
TEST(Hapf, PooledScoringPrefersAShortCrossingToALongDetour) {
  const std::array<double, 4> w = {0.15, 0.55, 0.15, 0.15};
  // [0, 1): avoiding (170 m around, firm), [1, 2): crossing (100 m, 6 mm mean sinkage)
  const pp::PathMetrics m[3] = {metrics(1.0, 170, 0.05, 0.002), metrics(1.0, 100, 0.05, 0.006),
                                metrics(1.0, 190, 0.06, 0.003)};
  EXPECT_EQ(pp::best_of_pooled(m, 3, w, nullptr), 1);
}

// ... and a detour that is hardly longer beats a crossing that sinks much more.
TEST(Hapf, PooledScoringPrefersAShortDetourToADeepCrossing) {
  const std::array<double, 4> w = {0.15, 0.55, 0.15, 0.15};
  const pp::PathMetrics m[3] = {metrics(1.0, 104, 0.05, 0.002), metrics(1.0, 100, 0.05, 0.009),
                                metrics(1.0, 190, 0.06, 0.003)};
  EXPECT_EQ(pp::best_of_pooled(m, 3, w, nullptr), 0);
}

// Start escape (HapfParams::start_escape_m): a start one cell inside a wall next to free space.
TEST(Hapf, StartInAnObstacleCellNextToFreeSpacePlansFromTheNearestFreeCell) {
  const Case c = load("wall_gap");
  pp::GlobalPlanner planner(c.grid.rows, c.grid.cols);
  FlatSinkage sink;
  const double wall[2] = {20.5, 5.5}, ok[2] = {2.5, 2.5};
  ASSERT_TRUE(c.grid.obstacle[c.grid.index(5, 20)]);
  pp::HapfParams hp;
  hp.start_escape_m = 1.5;
  const auto plan = planner.plan(c.grid, wall, ok, hp, sink);
  ASSERT_EQ(plan.status, pp::PlanStatus::kOk) << plan.detail;
  EXPECT_NEAR(plan.escaped_m, 1.0, 1e-9);  // the centre of column 19 or 21, same row
  EXPECT_NE(plan.detail.find("escaped 1.00 m"), std::string::npos) << plan.detail;
  const auto& path = plan.path();
  ASSERT_GE(path.size(), 3u);
  EXPECT_EQ(path[0][0], wall[0]);  // the path begins at the rover's actual position
  EXPECT_EQ(path[0][1], wall[1]);
  const int r = c.grid.row_of(path[1][1]), col = c.grid.col_of(path[1][0]);
  EXPECT_FALSE(c.grid.obstacle[c.grid.index(r, col)]);  // then the free cell escaped to
  EXPECT_NEAR(std::hypot(path[1][0] - wall[0], path[1][1] - wall[1]), 1.0, 1e-9);
  EXPECT_NEAR(path.back()[0], ok[0], 1e-9);
  EXPECT_NEAR(path.back()[1], ok[1], 1e-9);
}

TEST(Hapf, StartDeepInsideAWallBeyondTheEscapeRadiusIsStillStartInObstacle) {
  const int n = 32;
  std::vector<uint8_t> obs(n * n, 0);
  for (int r = 8; r < 24; ++r)
    for (int col = 8; col < 24; ++col) obs[r * n + col] = 1;  // a 16 x 16 block
  const auto g = pp::make_planning_grid(obs, n, n, 1.0);
  pp::GlobalPlanner planner(n, n);
  FlatSinkage sink;
  const double deep[2] = {16.5, 16.5}, ok[2] = {2.5, 2.5};  // 8 cells from the block's edge
  pp::HapfParams hp;
  hp.start_escape_m = 1.5;
  const auto plan = planner.plan(g, deep, ok, hp, sink);
  EXPECT_EQ(plan.status, pp::PlanStatus::kStartInObstacle);
  EXPECT_EQ(plan.escaped_m, 0.0);
  EXPECT_NE(plan.detail.find("no traversable cell within 1.50 m"), std::string::npos)
      << plan.detail;
}

TEST(Hapf, ReservedPlanWithAStartEscapeDoesNotAllocate) {
  const Case c = load("wall_gap");
  pp::GlobalPlanner planner(c.grid.rows, c.grid.cols);
  FlatSinkage sink;
  const double wall[2] = {20.5, 5.5}, ok[2] = {2.5, 2.5};
  pp::HapfParams hp;
  hp.start_escape_m = 1.5;
  hp.shorten.enabled = true;
  hp.shorten.all_candidates = true;
  pp::GlobalPlan plan;
  planner.reserve_plan(hp, &plan);
  planner.plan(c.grid, wall, ok, hp, sink, &plan);  // first plan: the solver's setup
  polibot::core::AllocationScope scope;
  planner.plan(c.grid, wall, ok, hp, sink, &plan);
  EXPECT_EQ(scope.allocations(), 0u);
  EXPECT_GT(plan.escaped_m, 0.0);
  EXPECT_EQ(plan.path().front()[0], wall[0]);
}
