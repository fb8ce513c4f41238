#include "polibot/core/terrain_patch_decoder.hpp"

#include <cmath>
#include <utility>

namespace polibot::core {

bool TerrainPatchDecoder::decode(const uint8_t* data, int size) {
  terrain_patch_t& m = *scratch_;
  if (m.decode(data, 0, size) < 0) return false;
  const int max_cells = terrain_patch_t::MAX_CELLS;
  if (m.rows < 2 || m.cols < 2 || m.rows > max_cells || m.cols > max_cells ||
      !(m.resolution_m > 0.0) || !std::isfinite(m.resolution_m) || !std::isfinite(m.origin_m[0]) ||
      !std::isfinite(m.origin_m[1]))
    return false;
  std::swap(msg_, scratch_);  // pointer swap: no copy of the 100 kB, no allocation
  return true;
}

}  // namespace polibot::core
