#pragma once
// The grid the planners work on (library polibot_planner): obstacles from the slope rule, slope
// components, material and clearance per cell, in the map frame of dtm.hpp (row 0 = lowest y,
// cell (r, c) centre at ((c + 0.5) res, (r + 0.5) res)).
#include <cstdint>
#include <vector>

#include "polibot/maps/dtm.hpp"
#include "polibot/maps/terrain_analysis.hpp"

namespace polibot::planner {

struct PlanningGrid {
  int rows = 0, cols = 0;
  double resolution_m = 1.0;
  std::vector<uint8_t> obstacle;    // 1 = obstacle (slope > tan α, Eq. 3.47, or unknown height)
  std::vector<float> slx, sly, sl;  // SlX, SlY, Sl (Eqs. 3.44-3.46), rise over run
  std::vector<int8_t> material;     // kMaterial*; -1 unknown (treated as paved for costs)
  std::vector<float>
      clearance;  // distance from the cell centre to the nearest obstacle centre, cells

  size_t index(int r, int c) const { return static_cast<size_t>(r) * cols + c; }
  bool in_bounds(int r, int c) const { return r >= 0 && c >= 0 && r < rows && c < cols; }
  bool contains(double x_m, double y_m) const {
    return x_m >= 0 && y_m >= 0 && x_m < cols * resolution_m && y_m < rows * resolution_m;
  }
  int col_of(double x_m) const;
  int row_of(double y_m) const;
  bool blocked(int r, int c) const { return !in_bounds(r, c) || obstacle[index(r, c)]; }
  // Exact distance (cells) from a continuous point (cell units, x = col, y = row) to the nearest
  // obstacle cell centre; capped at cap.
  double clearance_at(double xc, double yc, double cap = 1e9) const;
};

// DTM -> down-sample (integer factor, thesis: 3) -> slope map -> obstacle rule with α.
PlanningGrid make_planning_grid(const maps::Dtm& dtm, int downsample_factor, double alpha_rad);
// Occupancy grid (planner row convention) -> grid with flat terrain and paved material.
PlanningGrid make_planning_grid(const std::vector<uint8_t>& obstacle, int rows, int cols,
                                double resolution_m);
// Recomputes the clearance layer after obstacles changed.
void update_clearance(PlanningGrid& grid);
// The same without allocating (real-time path): ws reserved for at least the grid's size (else
// false and the layer is unchanged).
bool update_clearance(PlanningGrid& grid, maps::ClearanceTransform& ws);

}  // namespace polibot::planner
