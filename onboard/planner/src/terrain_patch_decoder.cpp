#include "terrain_patch_decoder.hpp"

#include <algorithm>
#include <polibot/terrain_patch_t.hpp>

namespace polibot::planner {

struct TerrainPatchDecoder::Impl {
  terrain_patch_t msg{};
};

TerrainPatchDecoder::TerrainPatchDecoder() : impl_(std::make_unique<Impl>()) {}
TerrainPatchDecoder::~TerrainPatchDecoder() = default;

bool TerrainPatchDecoder::decode(const uint8_t* data, int size) {
  return impl_->msg.decode(data, 0, size) >= 0;
}

int64_t TerrainPatchDecoder::utime() const { return impl_->msg.utime; }

TerrainPatchView TerrainPatchDecoder::view() const {
  const terrain_patch_t& m = impl_->msg;
  TerrainPatchView v;
  v.origin_x_m = m.origin_m[0];
  v.origin_y_m = m.origin_m[1];
  v.resolution_m = m.resolution_m;
  v.rows = std::clamp<int>(m.rows, 0, 160);
  v.cols = std::clamp<int>(m.cols, 0, 160);
  v.row_stride = 160;  // height_m[160][160]
  v.height_m = &m.height_m[0][0];
  v.unknown_height = static_cast<float>(terrain_patch_t::UNKNOWN_HEIGHT);
  return v;
}

}  // namespace polibot::planner
