#pragma once
// Terrain analysis shared by the planner and the map generator (library polibot_maps):
// down-sampling, the slope map (thesis Eqs. 3.44-3.46), the obstacle rule (Eq. 3.47),
// 8-connected components and a clearance (distance-to-obstacle) transform.
#include <cstdint>
#include <vector>

#include "polibot/maps/dtm.hpp"

namespace polibot::maps {

// Block-average down-sampling by an integer factor (thesis: 0.98 m -> 2.94 m, factor 3). Unknown
// cells are ignored in the average; a block with no known cell stays unknown. The material is the
// worst (highest code) known material of the block, so soft patches never vanish.
Dtm downsample(const Dtm& dtm, int factor);

struct SlopeMap {
  int rows = 0, cols = 0;
  std::vector<float> slx;  // SlX, dZ/dx (Eq. 3.45), rise over run
  std::vector<float> sly;  // SlY, dZ/dy (Eq. 3.46)
  std::vector<float> sl;   // Sl, absolute slope (Eq. 3.44), rise over run
};

// Central differences over 2a (the thesis prints /a, a typo for the central difference), one-sided
// at borders and next to unknown cells; cells with no known neighbour on an axis get 0 on that
// axis. Unknown cells get 0 slope (they are obstacles anyway).
SlopeMap compute_slope(const Dtm& dtm);

// Eq. 3.47: obstacle where Sl > tan(alpha) (the thesis prints tan^-1, meaning the slope whose angle
// is alpha), and wherever the height is unknown. alpha_rad default 20 deg.
std::vector<uint8_t> obstacle_map(const Dtm& dtm, const SlopeMap& slope, double alpha_rad);

// 8-connected labels of free cells (obstacle == 0); obstacles get -1. Diagonal moves between two
// blocked orthogonal neighbours are not allowed (no corner cutting). Returns the number of labels.
// stack: optional work buffer (no allocation when its capacity covers rows * cols and labels
// already has that size).
int label_components(const std::vector<uint8_t>& obstacle, int rows, int cols,
                     std::vector<int32_t>* labels, std::vector<int32_t>* stack = nullptr);

// Euclidean distance (cells) from every cell centre to the nearest obstacle cell centre; borders of
// the map are not obstacles. Uses OpenCV's exact distance transform.
std::vector<float> clearance_cells(const std::vector<uint8_t>& obstacle, int rows, int cols);

// The same distances as clearance_cells, into the caller's buffer and without allocating after
// reserve(): for a planner that changes obstacles inside its real-time step (an immobilization, an
// avoided sand region). Written by hand because OpenCV's distanceTransform allocates its work
// buffers on every call. Exact Euclidean transform of Felzenszwalb & Huttenlocher ("Distance
// Transforms of Sampled Functions", Theory of Computing 8, 2012): a 1-D lower envelope of
// parabolas down each column, then along each row. Equal to clearance_cells cell for cell
// (tested); a map without any obstacle gets OpenCV's value for "none" (sqrt(1e15) cells).
class ClearanceTransform {
 public:
  void reserve(int rows, int cols);  // allocates; rows, cols >= 1
  // out: rows * cols values, row-major. false (out untouched) when the grid exceeds the reserve.
  bool compute(const uint8_t* obstacle, int rows, int cols, float* out);

 private:
  // One line: the samples are copied to line_ first, so d may be the line itself.
  void envelope_1d(double* d, int n, int stride);
  std::vector<double> col_;   // squared distances, rows * cols
  std::vector<double> line_;  // the line being transformed, max(rows, cols)
  std::vector<double> z_;    // envelope boundaries, n + 1
  std::vector<int> v_;       // envelope parabola centres, n
  int rows_ = 0, cols_ = 0;
};

}  // namespace polibot::maps
