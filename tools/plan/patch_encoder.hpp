#pragma once
// Encodes a terrain_patch_t (POLIBOT_TERRAIN_PATCH) from a height function.
#include <cstdint>
#include <vector>

namespace polibot::plan_tool {

// heights: rows*cols row-major, row 0 at the lowest y; unknown cells -9999. rows, cols <= 160.
std::vector<uint8_t> encode_terrain_patch(int64_t utime, double origin_x_m, double origin_y_m,
                                          double resolution_m, int rows, int cols,
                                          const std::vector<float>& heights);

}  // namespace polibot::plan_tool
