#pragma once
// Path post-processing (issue 13), library polibot_planner: string pulling of a planned polyline
// within the same traversability rule. A segment is acceptable when every sample of it (<= 0.05
// cell apart) lies in a free cell (obstacle cells include the cells over the slope limit, Eq. 3.47,
// so the slope limit holds too) and keeps `need` cells from every obstacle centre, where need =
// min(min_clearance_cells, the smallest clearance of the input path): the shortened path is never
// closer to an obstacle than the streamline it came from, nor than the rule asks.
// Greedy: from each kept point the farthest later point reachable by an acceptable segment, found
// by doubling then bisection over the point index (visibility along a path is nearly monotone;
// every kept segment is checked, so the result is always valid, only possibly not the shortest).
// Allocates (offline tools, the global plan); not for the 10 Hz cycle.
#include <array>
#include <vector>

#include "polibot/planner/planning_grid.hpp"

namespace polibot::planner {

struct ShortenStats {
  double need_cells = 0;    // clearance kept by every segment
  double length_in_m = 0;   // input polyline length
  double length_out_m = 0;  // output polyline length (<= length_in_m)
  int segment_checks = 0;   // segments tested
};

// Shortened copy of pts (map metres, start first; the first and last points are kept).
std::vector<std::array<double, 2>> shorten_path(const PlanningGrid& grid,
                                                const std::vector<std::array<double, 2>>& pts,
                                                double min_clearance_cells,
                                                ShortenStats* stats = nullptr);

// Smallest clearance (cells) along a polyline, sampled <= 0.05 cell apart.
double polyline_min_clearance_cells(const PlanningGrid& grid,
                                    const std::vector<std::array<double, 2>>& pts);

}  // namespace polibot::planner
