#pragma once
// Decodes POLIBOT_TERRAIN_PATCH (terrain_patch_t, 100 kB) into a message allocated once, so a
// node's on_lcm never puts it on the stack or the heap. Shared by every node that reads patches.
#include <cstdint>
#include <memory>
#include <polibot/terrain_patch_t.hpp>

namespace polibot::core {

class TerrainPatchDecoder {
 public:
  TerrainPatchDecoder() : msg_(std::make_unique<terrain_patch_t>()) {}
  // Decodes and validates: 2..MAX_CELLS rows and cols, finite origin, finite resolution > 0.
  // Returns false (the previous patch stays) on bytes that do not decode or fail validation.
  bool decode(const uint8_t* data, int size);
  // The last valid patch (heights: msg().height_m[row][col], row 0 at the lowest y).
  const terrain_patch_t& msg() const { return *msg_; }
  static float unknown_height() { return static_cast<float>(terrain_patch_t::UNKNOWN_HEIGHT); }

 private:
  std::unique_ptr<terrain_patch_t> msg_;
  std::unique_ptr<terrain_patch_t> scratch_ = std::make_unique<terrain_patch_t>();
};

}  // namespace polibot::core
