// Plans across the synthetic Mars map with the installed libraries and the installed world
// description; prints "path <length_m> m <points> points" or the planner's reason.
#include <cmath>
#include <cstdio>

#include "polibot/core/resources.hpp"
#include "polibot/core/world.hpp"
#include "polibot/maps/mars_terrain.hpp"
#include "polibot/planner/hapf.hpp"
#include "polibot/planner/planning_grid.hpp"
#include "polibot/planner/sinkage_model.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: plan_mars WORLD.yaml\n");
    return 2;
  }
  namespace pp = polibot::planner;
  namespace maps = polibot::maps;
  const polibot::core::World world = polibot::core::load_world(argv[1]);
  const maps::MarsTerrain t = maps::generate_mars_scenario();
  const pp::PlanningGrid grid = pp::make_planning_grid(t.dtm, 4, 20.0 * M_PI / 180.0);
  const pp::BekkerSinkageModel sinkage(pp::vehicle_params_from_world(world),
                                       pp::soil_table_from_world(world));
  pp::GlobalPlanner planner(grid.rows, grid.cols);
  const pp::GlobalPlan plan = planner.plan(grid, t.start_m, t.goal_m, pp::HapfParams{}, sinkage);
  const pp::CandidatePath* best = plan.best_path();
  if (best == nullptr) {
    std::printf("no path: %s\n", plan.detail.c_str());
    return 1;
  }
  double length = 0;
  for (size_t i = 1; i < best->points.size(); ++i)
    length += std::hypot(best->points[i][0] - best->points[i - 1][0],
                         best->points[i][1] - best->points[i - 1][1]);
  std::printf("path %.1f m %zu points\n", length, best->points.size());
  return 0;
}
