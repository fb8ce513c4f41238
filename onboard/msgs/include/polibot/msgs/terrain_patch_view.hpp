#pragma once
// A read-only view of a terrain patch's heights, what algorithms consume (no LCM in this header).
// The constants are those of lcmtypes/terrain_patch_t.lcm (terrain_patch.hpp checks they agree).
namespace polibot::msgs {

constexpr int kPatchMaxCells = 160;         // terrain_patch_t::MAX_CELLS: rows, cols <= this
constexpr float kUnknownHeight = -9999.0f;  // terrain_patch_t::UNKNOWN_HEIGHT: a cell never seen

struct TerrainPatchView {
  double origin_x_m = 0, origin_y_m = 0;  // centre of cell (0, 0), map frame
  double resolution_m = 0;
  int rows = 0, cols = 0, row_stride = 0;
  const float* height_m =
      nullptr;  // height_m[r * row_stride + c]; unknown_height marks unseen cells
  float unknown_height = kUnknownHeight;
  float at(int r, int c) const { return height_m[r * row_stride + c]; }
};

}  // namespace polibot::msgs
