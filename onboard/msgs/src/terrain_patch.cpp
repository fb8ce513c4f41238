#include "polibot/msgs/terrain_patch.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <utility>

#include "polibot/msgs/channels.hpp"

namespace polibot::msgs {

namespace {

using Delta = terrain_patch_delta_t;
// Byte offsets in an encoded terrain_patch_delta_t (8-byte fingerprint first): the counts are read
// before lcm-gen's decode, which resizes its vectors to them before checking the buffer length.
constexpr int kDeltaOffsetNRuns = 8 + 8 + 8 + 16 + 8 + 4 * 2;
constexpr int kDeltaHeaderBytes = kDeltaOffsetNRuns + 4 + 4;

int32_t read_be_i32(const uint8_t* p) {
  return static_cast<int32_t>((uint32_t{p[0]} << 24) | (uint32_t{p[1]} << 16) |
                              (uint32_t{p[2]} << 8) | uint32_t{p[3]});
}

uint32_t bits_of(float f) {
  uint32_t u;
  std::memcpy(&u, &f, sizeof u);
  return u;
}

// A height the decoder accepts in a delta.
bool height_ok(float h) {
  return h == kUnknownHeight || std::fabs(h) <= TerrainPatchDecoder::kMaxAbsHeightM;
}

void reserve_delta(Delta& d) {
  d.run_start.reserve(Delta::MAX_RUNS);
  d.run_length.reserve(Delta::MAX_RUNS);
  d.height_m.reserve(Delta::MAX_VALUES);
}

// The held patch p moved by (sr, sc) cells: out(r, c) = p(r + sr, c + sc), unknown outside p.
// Every cell of out is written (beyond rows x cols: unknown), as TerrainPatchWriter leaves them.
void shifted(const terrain_patch_t& p, int sr, int sc, terrain_patch_t& out) {
  const int rows = p.rows, cols = p.cols;
  const int c0 = std::clamp(-sc, 0, cols), c1 = std::clamp(cols - sc, 0, cols);
  for (int r = 0; r < kPatchMaxCells; ++r) {
    float* o = out.height_m[r];
    const int src = r + sr;
    if (r >= rows || src < 0 || src >= rows || c1 <= c0) {
      std::fill(o, o + kPatchMaxCells, kUnknownHeight);
      continue;
    }
    std::fill(o, o + c0, kUnknownHeight);
    std::memcpy(o + c0, p.height_m[src] + c0 + sc, sizeof(float) * (c1 - c0));
    std::fill(o + c1, o + kPatchMaxCells, kUnknownHeight);
  }
}

// The origin of a delta moved by shift cells from base_m (the decoder's check).
bool shift_ok(double base_m, double to_m, int shift, double res) {
  return std::fabs(to_m) <= TerrainPatchDecoder::kMaxAbsOriginM &&
         std::fabs(to_m - (base_m + shift * res)) <= 1e-3 * res;
}

// Cells the window moved by: from the origins, when they differ by a whole number of cells (by
// the decoder's own test, so the encoder never sends a delta the decoder would reject).
bool cell_shift(double from_m, double to_m, double res, int16_t& shift) {
  const double s = (to_m - from_m) / res;
  if (!(std::fabs(s) < 16384.0)) return false;
  const int k = static_cast<int>(std::nearbyint(s));
  if (!shift_ok(from_m, to_m, k, res)) return false;
  shift = static_cast<int16_t>(k);
  return true;
}

}  // namespace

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

TerrainPatchDeltaEncoder::TerrainPatchDeltaEncoder(int64_t keyframe_period_us, int64_t startup_us)
    : keyframe_period_us_(keyframe_period_us), startup_us_(startup_us) {
  reserve_delta(*delta_);
}

bool TerrainPatchDeltaEncoder::encode(const terrain_patch_t& full) {
  begin(full);
  while (!advance(kPatchMaxCells)) {
  }
  return delta_ok_;
}

void TerrainPatchDeltaEncoder::begin(const terrain_patch_t& full) {
  full_ = &full;
  compare_row_ = 0;
  copy_row_ = 0;
  if (!have_prev_) first_utime_ = full.utime;
  delta_ok_ = keyframe_period_us_ > 0 && have_prev_ && full.utime - first_utime_ >= startup_us_ &&
              full.utime - keyframe_utime_ < keyframe_period_us_ && delta_header(full);
}

// Compares first (the delta reads rows of the previous patch shifted by the window's move), then
// remembers `full` row by row as the new base (the 100 kB copy, no allocation).
bool TerrainPatchDeltaEncoder::advance(int rows) {
  const terrain_patch_t& full = *full_;
  rows = std::max(1, rows);
  if (delta_ok_ && compare_row_ < full.rows) {
    const int r1 = std::min<int>(full.rows, compare_row_ + rows);
    delta_ok_ = compare_rows(compare_row_, r1);
    compare_row_ = r1;
    return false;
  }
  const int r1 = std::min(kPatchMaxCells, copy_row_ + rows);
  std::memcpy(prev_->height_m[copy_row_], full.height_m[copy_row_],
              sizeof(full.height_m[0]) * static_cast<size_t>(r1 - copy_row_));
  copy_row_ = r1;
  if (copy_row_ < kPatchMaxCells) return false;
  finish();
  return true;
}

void TerrainPatchDeltaEncoder::finish() {
  const terrain_patch_t& full = *full_;
  if (delta_ok_) {
    Delta& d = *delta_;
    d.n_runs = static_cast<int32_t>(d.run_start.size());
    d.n_values = static_cast<int32_t>(d.height_m.size());
    ++deltas_;
  } else {
    ++keyframes_;
    keyframe_utime_ = full.utime;
  }
  // Every field but the heights (copied by advance): what `*prev_ = full` copied.
  static_assert(offsetof(terrain_patch_t, height_m) == 8 + 2 * 8 + 8 + 2 + 2 &&
                    sizeof(terrain_patch_t) == 102440,
                "terrain_patch_t gained a field: remember it here");
  prev_->utime = full.utime;
  prev_->origin_m[0] = full.origin_m[0];
  prev_->origin_m[1] = full.origin_m[1];
  prev_->resolution_m = full.resolution_m;
  prev_->rows = full.rows;
  prev_->cols = full.cols;
  have_prev_ = true;
  full_ = nullptr;
}

// Whether a delta can carry `full` at all (geometry, time, a whole-cell shift); fills the header.
bool TerrainPatchDeltaEncoder::delta_header(const terrain_patch_t& full) {
  const terrain_patch_t& p = *prev_;
  Delta& d = *delta_;
  if (full.utime <= p.utime || full.rows != p.rows || full.cols != p.cols ||
      full.resolution_m != p.resolution_m || full.rows < 1 || full.cols < 1 ||
      full.rows > kPatchMaxCells || full.cols > kPatchMaxCells)
    return false;
  if (!cell_shift(p.origin_m[0], full.origin_m[0], p.resolution_m, d.shift_cols) ||
      !cell_shift(p.origin_m[1], full.origin_m[1], p.resolution_m, d.shift_rows))
    return false;
  d.run_start.clear();
  d.run_length.clear();
  d.height_m.clear();
  d.utime = full.utime;
  d.base_utime = p.utime;
  d.origin_m[0] = full.origin_m[0];
  d.origin_m[1] = full.origin_m[1];
  d.resolution_m = full.resolution_m;
  d.rows = full.rows;
  d.cols = full.cols;
  return true;
}

// Rows [r0, r1) of the delta: runs of the cells whose bits changed. false: no delta (a changed
// height the decoder would reject, or more than a quarter of the cells).
bool TerrainPatchDeltaEncoder::compare_rows(int r0, int r1) {
  const terrain_patch_t& full = *full_;
  const terrain_patch_t& p = *prev_;
  Delta& d = *delta_;
  const int rows = full.rows, cols = full.cols, sr = d.shift_rows, sc = d.shift_cols;
  const int max_values = rows * cols / 4;
  for (int r = r0; r < r1; ++r) {
    const int src = r + sr;
    for (int c = 0; c < cols; ++c) {
      const float h = full.height_m[r][c];
      const int sc_c = c + sc;
      const float before = src >= 0 && src < rows && sc_c >= 0 && sc_c < cols
                               ? p.height_m[src][sc_c]
                               : kUnknownHeight;
      if (bits_of(h) == bits_of(before)) continue;
      if (!height_ok(h) || static_cast<int>(d.height_m.size()) >= max_values) return false;
      const int32_t idx = r * cols + c;
      if (!d.run_start.empty() && d.run_start.back() + d.run_length.back() == idx) {
        ++d.run_length.back();
      } else {
        d.run_start.push_back(idx);
        d.run_length.push_back(1);
      }
      d.height_m.push_back(h);
    }
  }
  return true;
}

TerrainPatchDecoder::TerrainPatchDecoder() : msg_(std::make_unique<terrain_patch_t>()) {
  reserve_delta(*delta_);
}

bool TerrainPatchDecoder::is_patch_channel(const char* channel) {
  return std::strcmp(channel, kTerrainPatch) == 0 || std::strcmp(channel, kTerrainPatchDelta) == 0;
}

bool TerrainPatchDecoder::decode_channel(const char* channel, const uint8_t* data, int size) {
  if (std::strcmp(channel, kTerrainPatch) == 0) return decode(data, size);
  if (std::strcmp(channel, kTerrainPatchDelta) == 0) return decode_delta(data, size);
  return false;
}

int64_t TerrainPatchDecoder::deltas_rejected() const {
  int64_t n = 0;
  for (int64_t r : rejected_) n += r;
  return n;
}

const char* TerrainPatchDecoder::delta_counter_name(int i) {
  static const char* const kNames[kNumDeltaCounters] = {
      "patch_deltas_applied",          "patch_delta_rejected_decode",
      "patch_delta_rejected_no_base",  "patch_delta_rejected_out_of_order",
      "patch_delta_rejected_geometry", "patch_delta_rejected_shift",
      "patch_delta_rejected_runs",     "patch_delta_rejected_height"};
  return i >= 0 && i < kNumDeltaCounters ? kNames[i] : "";
}

int64_t TerrainPatchDecoder::delta_counter_value(int i) const {
  if (i == 0) return deltas_applied_;
  return i > 0 && i < kNumDeltaCounters ? rejected_[i - 1] : 0;
}

bool TerrainPatchDecoder::decode_delta(const uint8_t* data, int size) {
  const DeltaReject r = apply_delta(data, size);
  if (r != kRejectCount) {
    ++rejected_[r];
    return false;
  }
  ++deltas_applied_;
  return true;
}

TerrainPatchDecoder::DeltaReject TerrainPatchDecoder::apply_delta(const uint8_t* data, int size) {
  // Edge: counts within MAX_*, the size exactly what they say, then lcm-gen's decode (fingerprint).
  if (data == nullptr || size < kDeltaHeaderBytes) return kRejectDecode;
  const int64_t n_runs = read_be_i32(data + kDeltaOffsetNRuns);
  const int64_t n_values = read_be_i32(data + kDeltaOffsetNRuns + 4);
  if (n_runs < 0 || n_runs > Delta::MAX_RUNS || n_values < 0 || n_values > Delta::MAX_VALUES ||
      size != kDeltaHeaderBytes + 8 * n_runs + 4 * n_values)
    return kRejectDecode;
  Delta& d = *delta_;
  if (d.decode(data, 0, size) != size) return kRejectDecode;
  const terrain_patch_t& base = *msg_;
  if (!have_patch_) return kRejectNoBase;
  if (d.utime <= base.utime) return kRejectOutOfOrder;
  if (d.base_utime != base.utime) return kRejectNoBase;
  if (d.rows != base.rows || d.cols != base.cols || d.resolution_m != base.resolution_m)
    return kRejectGeometry;
  const double res = base.resolution_m;
  for (int i = 0; i < 2; ++i) {
    const int shift = i == 0 ? d.shift_cols : d.shift_rows;
    if (!shift_ok(base.origin_m[i], d.origin_m[i], shift, res)) return kRejectShift;
  }
  const int64_t cells = int64_t{base.rows} * base.cols;
  int64_t end = 0, sum = 0;
  for (int64_t i = 0; i < n_runs; ++i) {
    const int64_t s = d.run_start[i], len = d.run_length[i];
    if (len < 1 || s < end || s > cells - len) return kRejectRuns;
    end = s + len;
    sum += len;
  }
  if (sum != n_values) return kRejectRuns;
  for (int64_t i = 0; i < n_values; ++i)
    if (!height_ok(d.height_m[i])) return kRejectHeight;
  // Valid: build the new patch in the scratch buffer, then swap it in.
  terrain_patch_t& out = *scratch_;
  shifted(base, d.shift_rows, d.shift_cols, out);
  out.utime = d.utime;
  out.origin_m[0] = d.origin_m[0];
  out.origin_m[1] = d.origin_m[1];
  out.resolution_m = base.resolution_m;
  out.rows = base.rows;
  out.cols = base.cols;
  const int cols = base.cols;
  const float* v = d.height_m.data();
  for (int64_t i = 0; i < n_runs; ++i)
    for (int64_t k = d.run_start[i], e = k + d.run_length[i]; k < e; ++k)
      out.height_m[k / cols][k % cols] = *v++;
  std::swap(msg_, scratch_);
  return kRejectCount;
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
  have_patch_ = true;
  return true;
}

}  // namespace polibot::msgs
