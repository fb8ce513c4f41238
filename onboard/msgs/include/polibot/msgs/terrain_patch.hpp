#pragma once
// POLIBOT_TERRAIN_PATCH (terrain_patch_t, 100 kB) and POLIBOT_TERRAIN_PATCH_DELTA
// (terrain_patch_delta_t, what changed since the previous patch): the one encoder, decoder and view
// of the patch. A sender publishes a full patch (keyframe) every few seconds and deltas in between
// (TerrainPatchDeltaEncoder); TerrainPatchDecoder rebuilds from both exactly the full patch the
// sender would have sent. Writer, encoder and decoder hold their messages on the heap, allocated
// once at construction, so a node's step / on_lcm never puts them on the stack and never allocates.
#include <cstdint>
#include <memory>
#include <polibot/terrain_patch_delta_t.hpp>
#include <polibot/terrain_patch_t.hpp>
#include <vector>

#include "polibot/msgs/terrain_patch_view.hpp"

namespace polibot::msgs {

static_assert(kPatchMaxCells == terrain_patch_t::MAX_CELLS, "terrain_patch_t.lcm MAX_CELLS");
static_assert(kUnknownHeight == static_cast<float>(terrain_patch_t::UNKNOWN_HEIGHT),
              "terrain_patch_t.lcm UNKNOWN_HEIGHT");
static_assert(terrain_patch_delta_t::MAX_VALUES == kPatchMaxCells * kPatchMaxCells,
              "terrain_patch_delta_t.lcm MAX_VALUES");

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

// Sender side of the delta stream: given each full patch the sender would publish, decides whether
// to publish it (a keyframe, on POLIBOT_TERRAIN_PATCH) or the delta from the previous patch (on
// POLIBOT_TERRAIN_PATCH_DELTA). A keyframe goes out for every patch of the first startup_us of
// patch time (readers that start with the sender get a patch as soon as they listen, not up to a
// keyframe period later), then every keyframe_period_us of patch time, when the size or
// resolution changed, when the window moved by a non-integer number of cells, when time went
// backwards, when a changed height would be rejected by the decoder (not finite, beyond
// kMaxAbsHeightM) and when the delta would carry more than a quarter of the cells.
// keyframe_period_us <= 0: every patch is a keyframe (no deltas). Changed cells are found by
// comparing bits, so the rebuilt patch is identical whatever the sender computed (every field and
// the valid rows x cols; cells beyond them are UNKNOWN_HEIGHT, as TerrainPatchWriter leaves them).
class TerrainPatchDeltaEncoder {
 public:
  explicit TerrainPatchDeltaEncoder(int64_t keyframe_period_us, int64_t startup_us = 0);
  // true: publish delta(); false: publish full itself. Remembers full as the new base either way.
  bool encode(const terrain_patch_t& full);
  // encode() in slices, for a sender with a time budget per step (the simulator at 8x: comparing
  // and remembering 2 x 100 kB of cells costs more than its 125 us step when the caches are cold):
  // begin(full), then advance(rows) until it returns true, each call comparing or copying up to
  // `rows` rows (rows >= 1); then is_delta() is what encode(full) returns and delta() the same
  // message. Precondition: `full` is not changed or destroyed until advance() returned true.
  void begin(const terrain_patch_t& full);
  bool advance(int rows);
  bool is_delta() const { return delta_ok_; }
  const terrain_patch_delta_t& delta() const { return *delta_; }
  int64_t keyframes() const { return keyframes_; }
  int64_t deltas() const { return deltas_; }

 private:
  bool delta_header(const terrain_patch_t& full);
  bool compare_rows(int r0, int r1);
  void finish();
  int64_t keyframe_period_us_, startup_us_;
  // The patch being encoded (begin .. advance true): next row to compare, next row to remember.
  const terrain_patch_t* full_ = nullptr;
  int compare_row_ = 0, copy_row_ = 0;
  bool delta_ok_ = false;
  std::unique_ptr<terrain_patch_t> prev_ = std::make_unique<terrain_patch_t>();
  std::unique_ptr<terrain_patch_delta_t> delta_ = std::make_unique<terrain_patch_delta_t>();
  bool have_prev_ = false;
  int64_t keyframe_utime_ = 0, first_utime_ = 0;
  int64_t keyframes_ = 0, deltas_ = 0;
};

class TerrainPatchDecoder {
 public:
  TerrainPatchDecoder();
  // Why a delta was rejected (never applied; the held patch stays).
  enum DeltaReject {
    kRejectDecode,      // bytes do not decode, counts beyond MAX_*, size disagrees with the counts
    kRejectNoBase,      // no patch held, or base_utime is not the held patch (a message was lost)
    kRejectOutOfOrder,  // utime not after the held patch's
    kRejectGeometry,    // rows, cols or resolution differ from the held patch
    kRejectShift,       // origin not finite, beyond kMaxAbsOriginM or not base origin + shift
    kRejectRuns,        // a run out of the window, overlapping, unordered, or lengths != n_values
    kRejectHeight,      // a height not finite or beyond kMaxAbsHeightM (and not UNKNOWN_HEIGHT)
    kRejectCount
  };
  // Limits of a valid patch (beyond them the message is rejected).
  static constexpr double kMinResolutionM = 1e-3, kMaxResolutionM = 100.0;
  static constexpr double kMaxAbsOriginM = 1e7;
  static constexpr float kMaxAbsHeightM = 1e5f;  // larger, NaN or inf heights -> unknown cells
  // Decodes and validates: 2..MAX_CELLS rows and cols, |origin| <= kMaxAbsOriginM, resolution in
  // [kMinResolutionM, kMaxResolutionM]. Returns false (the previous patch stays) on bytes that do
  // not decode or fail validation. Cells whose height is not finite or beyond kMaxAbsHeightM are
  // set to UNKNOWN_HEIGHT (counted by cells_sanitized()).
  bool decode(const uint8_t* data, int size);
  // Decodes a terrain_patch_delta_t and applies it to the held patch (see the .lcm). Returns false
  // and counts the reason when it does not apply; the held patch then stays as it was.
  bool decode_delta(const uint8_t* data, int size);
  // A message of either patch channel: decode() for POLIBOT_TERRAIN_PATCH, decode_delta() for
  // POLIBOT_TERRAIN_PATCH_DELTA, false for any other channel.
  bool decode_channel(const char* channel, const uint8_t* data, int size);
  static bool is_patch_channel(const char* channel);
  int64_t cells_sanitized() const { return cells_sanitized_; }
  int64_t deltas_applied() const { return deltas_applied_; }
  int64_t deltas_rejected(DeltaReject reason) const { return rejected_[reason]; }
  int64_t deltas_rejected() const;  // all reasons
  // Node counters of the delta path: "patch_deltas_applied", then "patch_delta_rejected_<reason>".
  static constexpr int kNumDeltaCounters = 1 + kRejectCount;
  static const char* delta_counter_name(int i);
  int64_t delta_counter_value(int i) const;
  // The last valid patch (heights: msg().height_m[row][col], row 0 at the lowest y).
  const terrain_patch_t& msg() const { return *msg_; }
  TerrainPatchView view() const { return view_of(*msg_); }
  static float unknown_height() { return kUnknownHeight; }

 private:
  std::unique_ptr<terrain_patch_t> msg_;
  std::unique_ptr<terrain_patch_t> scratch_ = std::make_unique<terrain_patch_t>();
  std::unique_ptr<terrain_patch_delta_t> delta_ = std::make_unique<terrain_patch_delta_t>();
  DeltaReject apply_delta(const uint8_t* data, int size);
  bool have_patch_ = false;
  int64_t cells_sanitized_ = 0;
  int64_t deltas_applied_ = 0;
  int64_t rejected_[kRejectCount] = {};
};

}  // namespace polibot::msgs
