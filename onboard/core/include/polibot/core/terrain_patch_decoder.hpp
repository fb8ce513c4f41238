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
  // Limits of a valid patch (beyond them the message is rejected).
  static constexpr double kMinResolutionM = 1e-3, kMaxResolutionM = 100.0;
  static constexpr double kMaxAbsOriginM = 1e7;
  static constexpr float kMaxAbsHeightM = 1e5f;  // larger, NaN or inf heights -> unknown cells
  // Decodes and validates: 2..MAX_CELLS rows and cols, |origin| <= kMaxAbsOriginM, resolution in
  // [kMinResolutionM, kMaxResolutionM]. Returns false (the previous patch stays) on bytes that do
  // not decode or fail validation. Cells whose height is not finite or beyond kMaxAbsHeightM are
  // set to UNKNOWN_HEIGHT (counted by cells_sanitized()).
  bool decode(const uint8_t* data, int size);
  int64_t cells_sanitized() const { return cells_sanitized_; }
  // The last valid patch (heights: msg().height_m[row][col], row 0 at the lowest y).
  const terrain_patch_t& msg() const { return *msg_; }
  static float unknown_height() { return static_cast<float>(terrain_patch_t::UNKNOWN_HEIGHT); }

 private:
  std::unique_ptr<terrain_patch_t> msg_;
  std::unique_ptr<terrain_patch_t> scratch_ = std::make_unique<terrain_patch_t>();
  int64_t cells_sanitized_ = 0;
};

}  // namespace polibot::core
