#pragma once
// Decodes terrain_patch_t (100 kB) into a member allocated once; decode() does not allocate.
#include <cstdint>
#include <memory>

namespace polibot::suspension {

struct PatchView {
  double origin_x_m = 0.0, origin_y_m = 0.0;  // centre of cell (0,0), map frame
  double resolution_m = 0.0;
  int rows = 0, cols = 0;
  const float* heights = nullptr;  // row-major, row stride = stride
  int stride = 0;
  float unknown = -9999.0f;  // terrain_patch_t::UNKNOWN_HEIGHT
};

class PatchDecoder {
 public:
  PatchDecoder();
  ~PatchDecoder();
  // Decodes and validates (sizes, finite origin/resolution). Returns false on bad data.
  bool decode(const uint8_t* data, int size);
  const PatchView& view() const { return view_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  PatchView view_;
};

}  // namespace polibot::suspension
