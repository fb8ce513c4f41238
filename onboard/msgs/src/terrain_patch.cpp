#include "polibot/msgs/terrain_patch.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

namespace polibot::msgs {

TerrainPatchView view_of(const terrain_patch_t& m) {
  TerrainPatchView v;
  v.origin_x_m = m.origin_m[0];
  v.origin_y_m = m.origin_m[1];
  v.resolution_m = m.resolution_m;
  v.rows = m.rows;
  v.cols = m.cols;
  v.row_stride = kPatchMaxCells;
  v.height_m = &m.height_m[0][0];
  v.unknown_height = kUnknownHeight;
  return v;
}

void TerrainPatchWriter::reset(int rows, int cols, double resolution_m) {
  msg_->rows = static_cast<int16_t>(std::clamp(rows, 1, kPatchMaxCells));
  msg_->cols = static_cast<int16_t>(std::clamp(cols, 1, kPatchMaxCells));
  msg_->resolution_m = resolution_m;
  for (auto& row : msg_->height_m) std::fill(std::begin(row), std::end(row), kUnknownHeight);
}

const terrain_patch_t& TerrainPatchWriter::stamp(int64_t utime, double origin_x_m,
                                                 double origin_y_m) {
  msg_->utime = utime;
  msg_->origin_m[0] = origin_x_m;
  msg_->origin_m[1] = origin_y_m;
  return *msg_;
}

std::vector<uint8_t> encode_terrain_patch(int64_t utime, double origin_x_m, double origin_y_m,
                                          double resolution_m, int rows, int cols,
                                          const float* heights) {
  TerrainPatchWriter w;
  w.reset(rows, cols, resolution_m);
  for (int r = 0; r < w.rows(); ++r)
    std::copy(heights + r * cols, heights + r * cols + w.cols(), w.row(r));
  const terrain_patch_t& m = w.stamp(utime, origin_x_m, origin_y_m);
  std::vector<uint8_t> buf(m.getEncodedSize());
  m.encode(buf.data(), 0, static_cast<int>(buf.size()));
  return buf;
}

bool TerrainPatchDecoder::decode(const uint8_t* data, int size) {
  terrain_patch_t& m = *scratch_;
  if (m.decode(data, 0, size) < 0) return false;
  if (m.rows < 2 || m.cols < 2 || m.rows > kPatchMaxCells || m.cols > kPatchMaxCells ||
      !(m.resolution_m >= kMinResolutionM && m.resolution_m <= kMaxResolutionM) ||
      !(std::fabs(m.origin_m[0]) <= kMaxAbsOriginM) ||
      !(std::fabs(m.origin_m[1]) <= kMaxAbsOriginM))
    return false;
  // Heights that are not a height (NaN, inf, beyond +-kMaxAbsHeightM) become unknown cells.
  for (int r = 0; r < m.rows; ++r)
    for (int c = 0; c < m.cols; ++c) {
      float& h = m.height_m[r][c];
      if (h != kUnknownHeight && !(std::fabs(h) <= kMaxAbsHeightM)) {
        h = kUnknownHeight;
        ++cells_sanitized_;
      }
    }
  std::swap(msg_, scratch_);  // pointer swap: no copy of the 100 kB, no allocation
  return true;
}

}  // namespace polibot::msgs
