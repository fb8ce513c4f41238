#include "polibot/planner/planning_grid.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "polibot/maps/terrain_analysis.hpp"

namespace polibot::planner {

int PlanningGrid::col_of(double x_m) const {
  return static_cast<int>(std::floor(x_m / resolution_m));
}
int PlanningGrid::row_of(double y_m) const {
  return static_cast<int>(std::floor(y_m / resolution_m));
}

double PlanningGrid::clearance_at(double xc, double yc, double cap) const {
  const int c0 = static_cast<int>(std::floor(xc)), r0 = static_cast<int>(std::floor(yc));
  if (!in_bounds(r0, c0)) return 0.0;
  const double dt = clearance[index(r0, c0)];
  // The nearest obstacle centre is within dt + sqrt(0.5) of any point of this cell.
  if (dt - 0.7072 >= cap) return cap;
  const int k = static_cast<int>(std::ceil(std::min<double>(dt + 1.0, 64.0)));
  double best = cap * cap;
  for (int r = std::max(0, r0 - k); r <= std::min(rows - 1, r0 + k); ++r)
    for (int c = std::max(0, c0 - k); c <= std::min(cols - 1, c0 + k); ++c) {
      if (!obstacle[index(r, c)]) continue;
      const double dx = c + 0.5 - xc, dy = r + 0.5 - yc;
      best = std::min(best, dx * dx + dy * dy);
    }
  return std::sqrt(best);
}

void update_clearance(PlanningGrid& g) {
  g.clearance = maps::clearance_cells(g.obstacle, g.rows, g.cols);
}

bool update_clearance(PlanningGrid& g, maps::ClearanceTransform& ws) {
  const size_t n = static_cast<size_t>(g.rows) * g.cols;
  if (g.clearance.size() != n || g.obstacle.size() != n) return false;
  return ws.compute(g.obstacle.data(), g.rows, g.cols, g.clearance.data());
}

PlanningGrid make_planning_grid(const maps::Dtm& dtm, int downsample_factor, double alpha_rad) {
  const maps::Dtm d = maps::downsample(dtm, downsample_factor);
  PlanningGrid g;
  g.rows = d.rows;
  g.cols = d.cols;
  g.resolution_m = d.resolution_m;
  maps::SlopeMap s = maps::compute_slope(d);
  g.obstacle = maps::obstacle_map(d, s, alpha_rad);
  g.slx = std::move(s.slx);
  g.sly = std::move(s.sly);
  g.sl = std::move(s.sl);
  g.material = d.material.size() == g.obstacle.size()
                   ? d.material
                   : std::vector<int8_t>(g.obstacle.size(), maps::kMaterialUnknown);
  update_clearance(g);
  return g;
}

PlanningGrid make_planning_grid(const std::vector<uint8_t>& obstacle, int rows, int cols,
                                double resolution_m) {
  if (obstacle.size() != static_cast<size_t>(rows) * cols)
    throw std::runtime_error("make_planning_grid: obstacle size does not match rows*cols");
  PlanningGrid g;
  g.rows = rows;
  g.cols = cols;
  g.resolution_m = resolution_m;
  g.obstacle = obstacle;
  g.slx.assign(obstacle.size(), 0.f);
  g.sly.assign(obstacle.size(), 0.f);
  g.sl.assign(obstacle.size(), 0.f);
  g.material.assign(obstacle.size(), maps::kMaterialPaved);
  update_clearance(g);
  return g;
}

}  // namespace polibot::planner
