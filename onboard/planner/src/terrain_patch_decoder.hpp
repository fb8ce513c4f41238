#pragma once
// Decodes terrain_patch_t into preallocated memory (the 100 KiB message is decoded once into a
// member, never on the stack).
#include <cstdint>
#include <memory>

#include "polibot/planner/local_planner.hpp"

namespace polibot::planner {

class TerrainPatchDecoder {
 public:
  TerrainPatchDecoder();  // allocates the message once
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
