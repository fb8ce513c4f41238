// Rolling local grid: shifts without reallocation, perceived obstacles become new obstacles with
// sources (Eq. 3.77), the local path avoids them, the sink appears off the global path, and the
// cycle does no heap allocation.
#include <gtest/gtest.h>

#include <cmath>

#include "polibot/core/alloc_counter.hpp"
#include "polibot/planner/hapf.hpp"
#include "polibot/planner/local_planner.hpp"

namespace pp = polibot::planner;

namespace {
class NoSinkage : public pp::SinkageModel {
 public:
  double sinkage_m(double, double, int) const override { return 0.0; }
};

// An open 60 m x 30 m field at 0.5 m (global), start left, goal right.
struct Fixture {
  pp::PlanningGrid grid = pp::make_planning_grid(std::vector<uint8_t>(120 * 60, 0), 60, 120, 0.5);
  pp::GlobalPlanner planner{60, 120};
  pp::GlobalPlan plan;
  std::vector<std::array<double, 2>> path;
  double start[2] = {5.0, 15.0}, goal[2] = {55.0, 15.0};
  Fixture() {
    NoSinkage s;
    plan = planner.plan(grid, start, goal, {}, s);
    path = plan.best_path()->points;
  }
};

pp::LocalPlannerParams params() {
  pp::LocalPlannerParams p;
  p.window_m = 10.0;
  p.resolution_m = 0.25;
  p.max_iterations = 20;
  return p;
}
}  // namespace

TEST(LocalPlanner, WindowShiftsWithoutReallocation) {
  Fixture f;
  ASSERT_EQ(f.plan.status, pp::PlanStatus::kOk);
  pp::LocalPlanner lp(params(), 512);
  lp.set_global(&f.grid, &f.planner, &f.path, f.goal, -1e3);
  const void* storage = lp.storage_id();
  lp.cycle(10.0, 15.0);
  const double ox = lp.origin_x_m();
  lp.cycle(12.0, 15.5);
  EXPECT_NEAR(lp.origin_x_m() - ox, 2.0, 1e-9);
  EXPECT_EQ(lp.storage_id(), storage);
  EXPECT_EQ(lp.shifts(), 2);
  lp.cycle(12.1, 15.5);  // same cell: no shift
  EXPECT_EQ(lp.shifts(), 2);
}

TEST(LocalPlanner, PerceivedRockBecomesNewObstacleAndPathAvoidsIt) {
  Fixture f;
  auto prm = params();
  pp::LocalPlanner lp(prm, 512);
  lp.set_global(&f.grid, &f.planner, &f.path, f.goal, -1e3);
  const double rx = 12.0, ry = 15.0;
  lp.place(rx, ry);
  // A patch with a 1 m tall block 2.5 m ahead of the rover.
  std::vector<float> h(40 * 40, 0.f);
  const double ox = rx - 5.0 + 0.125, oy = ry - 5.0 + 0.125;  // centre of cell (0,0)
  for (int r = 0; r < 40; ++r)
    for (int c = 0; c < 40; ++c) {
      const double x = ox + c * 0.25, y = oy + r * 0.25;
      if (std::fabs(x - (rx + 2.5)) < 0.6 && std::fabs(y - ry) < 1.0) h[r * 40 + c] = 1.0f;
    }
  pp::TerrainPatchView pv;
  pv.origin_x_m = ox;
  pv.origin_y_m = oy;
  pv.resolution_m = 0.25;
  pv.rows = pv.cols = pv.row_stride = 40;
  pv.height_m = h.data();
  lp.ingest_patch(pv);
  pp::LocalCycleResult res;
  for (int i = 0; i < 5; ++i) res = lp.cycle(rx, ry);  // a few warm-started cycles
  EXPECT_GT(res.new_obstacle_cells, 0);
  EXPECT_GT(res.n_sources, 0);
  ASSERT_TRUE(res.ok);
  ASSERT_GE(lp.path().size(), 4u);
  for (const auto& p : lp.path()) {
    const bool inside = std::fabs(p[0] - (rx + 2.5)) < 0.9 && std::fabs(p[1] - ry) < 1.3;
    EXPECT_FALSE(inside) << p[0] << "," << p[1];
  }
  // The path still progresses toward the goal.
  EXPECT_GT(lp.path().back()[0], rx + 1.0);
}

TEST(LocalPlanner, SinkPullsBackWhenOffThePath) {
  Fixture f;
  pp::LocalPlanner lp(params(), 512);
  lp.set_global(&f.grid, &f.planner, &f.path, f.goal, -1e3);
  const auto on = lp.cycle(20.0, 15.0);
  EXPECT_FALSE(on.sink_active);
  const auto off = lp.cycle(20.0, 19.0);
  EXPECT_TRUE(off.sink_active);
  EXPECT_GT(off.deviation_m, 1.0);
  EXPECT_GT(off.sink_m[0], 20.0);
}

TEST(LocalPlanner, CycleDoesNotAllocate) {
  Fixture f;
  pp::LocalPlanner lp(params(), 512);
  lp.set_global(&f.grid, &f.planner, &f.path, f.goal, -1e3);
  std::vector<float> h(40 * 40, 0.f);
  pp::TerrainPatchView pv;
  pv.resolution_m = 0.25;
  pv.rows = pv.cols = pv.row_stride = 40;
  pv.height_m = h.data();
  lp.cycle(10.0, 15.0);
  polibot::core::AllocationScope scope;
  for (int i = 0; i < 20; ++i) {
    const double x = 10.0 + 0.1 * i, y = 15.0 + 0.05 * i;
    pv.origin_x_m = x - 5.0;
    pv.origin_y_m = y - 5.0;
    lp.place(x, y);
    lp.ingest_patch(pv);
    lp.cycle(x, y);
  }
  EXPECT_EQ(scope.allocations(), 0u);
}
