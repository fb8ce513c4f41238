#pragma once
// The one traversability rule of the planners (issue 20), library polibot_planner. Every user says
// "solvable" with this rule: the NO_PATH connectivity check and the solve domain of the global
// planner (GlobalPlanner), the streamline tracer's discrete steps (trace_streamline), the
// field-guided fallback, the optimal grid baseline (grid_shortest_path) and the OMPL baselines of
// `polibot-plan bench` (their validity checker is clearance >= min_clearance_cells).
//
// Rule:
//  - a cell is traversable when it is on the map, not an obstacle, and its centre is at least
//    min_clearance_cells (cell widths) from every obstacle cell centre (PlanningGrid::clearance);
//  - moves are 8-connected between traversable cells; a diagonal move also needs both orthogonal
//    cells beside it traversable (no corner cutting: the rover never squeezes between two obstacle
//    cells that touch at a corner). These are the couplings of the 9-point Laplace stencil.
// With the default clearance of 1 cell every free cell is traversable, and a polyline through the
// centres of cells joined by allowed moves stays >= 1 cell from every obstacle centre everywhere
// (an orthogonal segment is >= 1 from every other cell centre row, a diagonal one >= 1 from all
// centres except the two orthogonal cells it needs free), i.e. exactly the continuous constraint
// the streamlines and the sampling planners are held to. For a larger clearance c the rule is
// checked at cell centres; points between them keep >= sqrt(c^2 - 1/4).
#include <array>
#include <cstdint>
#include <vector>

#include "polibot/planner/planning_grid.hpp"

namespace polibot::planner {

struct TraversabilityRule {
  double min_clearance_cells = 1.0;  // distance from a path point to the nearest obstacle centre
};

// 1 per traversable cell (rows*cols, row-major) into *out (resized; reuses capacity).
void traversable_mask(const PlanningGrid& grid, const TraversabilityRule& rule,
                      std::vector<uint8_t>* out);

// Marks in *component (rows*cols, resized, 1 = reachable) the cells reachable from (sr, sc) by
// allowed moves over `traversable` (a traversable_mask). Returns the number of cells marked (0 if
// the start itself is not traversable). *stack is work space (capacity rows*cols avoids
// allocation).
int flood_component(const std::vector<uint8_t>& traversable, int rows, int cols, int sr, int sc,
                    std::vector<uint8_t>* component, std::vector<int32_t>* stack);

// Is the move from (r, c) by (dr, dc) (each -1..1, not both 0) allowed on `traversable`?
inline bool move_allowed(const uint8_t* traversable, int rows, int cols, int r, int c, int dr,
                         int dc) {
  auto t = [&](int rr, int cc) {
    return rr >= 0 && cc >= 0 && rr < rows && cc < cols &&
           traversable[static_cast<size_t>(rr) * cols + cc];
  };
  if (!t(r + dr, c + dc)) return false;
  return !(dr && dc) || (t(r + dr, c) && t(r, c + dc));
}

}  // namespace polibot::planner
