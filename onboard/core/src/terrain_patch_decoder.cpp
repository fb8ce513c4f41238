#include "polibot/core/terrain_patch_decoder.hpp"

#include <cmath>
#include <utility>

namespace polibot::core {

bool TerrainPatchDecoder::decode(const uint8_t* data, int size) {
  terrain_patch_t& m = *scratch_;
  if (m.decode(data, 0, size) < 0) return false;
  const int max_cells = terrain_patch_t::MAX_CELLS;
  if (m.rows < 2 || m.cols < 2 || m.rows > max_cells || m.cols > max_cells ||
      !(m.resolution_m >= kMinResolutionM && m.resolution_m <= kMaxResolutionM) ||
      !(std::fabs(m.origin_m[0]) <= kMaxAbsOriginM) ||
      !(std::fabs(m.origin_m[1]) <= kMaxAbsOriginM))
    return false;
  // Heights that are not a height (NaN, inf, beyond +-kMaxAbsHeightM) become unknown cells.
  const float unknown = unknown_height();
  for (int r = 0; r < m.rows; ++r)
    for (int c = 0; c < m.cols; ++c) {
      float& h = m.height_m[r][c];
      if (h != unknown && !(std::fabs(h) <= kMaxAbsHeightM)) {
        h = unknown;
        ++cells_sanitized_;
      }
    }
  std::swap(msg_, scratch_);  // pointer swap: no copy of the 100 kB, no allocation
  return true;
}

}  // namespace polibot::core
