#pragma once
// POLIBOT_TERRAIN_PATCH (terrain_patch_t, 100 kB): the one encoder, decoder and view of the patch.
// Writer and decoder hold their message on the heap, allocated once at construction, so a node's
// step / on_lcm never puts it on the stack and never allocates.
#include <cstdint>
#include <memory>
#include <polibot/terrain_patch_t.hpp>
#include <vector>

#include "polibot/msgs/terrain_patch_view.hpp"

namespace polibot::msgs {

static_assert(kPatchMaxCells == terrain_patch_t::MAX_CELLS, "terrain_patch_t.lcm MAX_CELLS");
static_assert(kUnknownHeight == static_cast<float>(terrain_patch_t::UNKNOWN_HEIGHT),
              "terrain_patch_t.lcm UNKNOWN_HEIGHT");

// The heights of a decoded message (row stride kPatchMaxCells).
TerrainPatchView view_of(const terrain_patch_t& msg);

// Fills a patch in place: reset() once (all cells unknown), write rows, stamp() and publish msg().
class TerrainPatchWriter {
 public:
  TerrainPatchWriter() : msg_(std::make_unique<terrain_patch_t>()) {}
  // rows, cols in 1..kPatchMaxCells (clamped); every cell kUnknownHeight.
  void reset(int rows, int cols, double resolution_m);
  int rows() const { return msg_->rows; }
  int cols() const { return msg_->cols; }
  float* row(int r) { return msg_->height_m[r]; }  // cols valid floats
  // Sets time and origin (centre of cell (0, 0), map frame) and returns the message to publish.
  const terrain_patch_t& stamp(int64_t utime, double origin_x_m, double origin_y_m);
  const terrain_patch_t& msg() const { return *msg_; }

 private:
  std::unique_ptr<terrain_patch_t> msg_;
};

// Tools and tests: an encoded patch from rows*cols heights (row-major, row 0 at the lowest y,
// kUnknownHeight for unseen cells). rows, cols in 1..kPatchMaxCells. Allocates.
std::vector<uint8_t> encode_terrain_patch(int64_t utime, double origin_x_m, double origin_y_m,
                                          double resolution_m, int rows, int cols,
                                          const float* heights);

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
  TerrainPatchView view() const { return view_of(*msg_); }
  static float unknown_height() { return kUnknownHeight; }

 private:
  std::unique_ptr<terrain_patch_t> msg_;
  std::unique_ptr<terrain_patch_t> scratch_ = std::make_unique<terrain_patch_t>();
  int64_t cells_sanitized_ = 0;
};

}  // namespace polibot::msgs
