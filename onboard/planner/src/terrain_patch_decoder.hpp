#pragma once
// Decodes terrain_patch_t into preallocated memory. Isolated in its own translation unit because
// lcm-gen 1.3.1 emits `static const float UNKNOWN_HEIGHT = -9999.0;` in terrain_patch_t.hpp, which
// GCC rejects without -fpermissive (constexpr needed): only this file is built with it.
#include <cstdint>
#include <memory>

#include "polibot/planner/local_planner.hpp"

namespace polibot::planner {

class TerrainPatchDecoder {
 public:
  TerrainPatchDecoder();   // allocates the message once
  ~TerrainPatchDecoder();
  // False when the bytes do not decode. No allocation.
  bool decode(const uint8_t* data, int size);
  // View of the last decoded patch (valid until the next decode()).
  TerrainPatchView view() const;
  int64_t utime() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace polibot::planner
