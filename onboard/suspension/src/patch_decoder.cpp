#include "patch_decoder.hpp"

#include <cmath>
#include <polibot/terrain_patch_t.hpp>

namespace polibot::suspension {

struct PatchDecoder::Impl {
  polibot::terrain_patch_t msg{};
};

PatchDecoder::PatchDecoder() : impl_(std::make_unique<Impl>()) {}
PatchDecoder::~PatchDecoder() = default;

bool PatchDecoder::decode(const uint8_t* data, int size) {
  polibot::terrain_patch_t& m = impl_->msg;
  if (m.decode(data, 0, size) < 0) return false;
  const int max_cells = 160;  // terrain_patch_t::MAX_CELLS
  if (m.rows < 2 || m.cols < 2 || m.rows > max_cells || m.cols > max_cells ||
      !(m.resolution_m > 0.0) || !std::isfinite(m.resolution_m) || !std::isfinite(m.origin_m[0]) ||
      !std::isfinite(m.origin_m[1]))
    return false;
  view_.origin_x_m = m.origin_m[0];
  view_.origin_y_m = m.origin_m[1];
  view_.resolution_m = m.resolution_m;
  view_.rows = m.rows;
  view_.cols = m.cols;
  view_.heights = &m.height_m[0][0];
  view_.stride = max_cells;
  view_.unknown = static_cast<float>(polibot::terrain_patch_t::UNKNOWN_HEIGHT);
  return true;
}

}  // namespace polibot::suspension
