#pragma once
// Optimal 8-connected grid path (Dijkstra with the octile metric, no corner cutting: a diagonal
// move needs both orthogonal cells free, the MovingAI convention), library polibot_planner. The
// baseline the HAPF paths are compared with.
#include <array>
#include <cstdint>
#include <vector>

#include "polibot/planner/planning_grid.hpp"
#include "polibot/planner/traversability.hpp"

namespace polibot::planner {

struct GridPath {
  bool found = false;
  double length_cells = 0.0;              // octile length
  std::vector<std::array<int, 2>> cells;  // (row, col), start first
};

GridPath dijkstra_8(const std::vector<uint8_t>& obstacle, int rows, int cols, int start_r,
                    int start_c, int goal_r, int goal_c);

// The optimal path under the planners' traversability rule (traversability.hpp): dijkstra_8 over
// the cells that are not traversable. With the default clearance of 1 cell identical to
// dijkstra_8(grid.obstacle, ...).
GridPath grid_shortest_path(const PlanningGrid& grid, const TraversabilityRule& rule, int start_r,
                            int start_c, int goal_r, int goal_c);

}  // namespace polibot::planner
