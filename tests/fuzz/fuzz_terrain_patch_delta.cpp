// TerrainPatchDecoder::decode_delta (POLIBOT_TERRAIN_PATCH_DELTA) on fuzzed messages, applied one
// after the other to a held patch that starts, for every input, as the same full keyframe
// (utime 1000000, 160 x 160 cells of 0.25 m at the origin). Input: byte 0 = flags (bit 0: prefix
// the terrain_patch_delta_t fingerprint to each message, so the fuzzer explores the fields, not
// the hash), then messages, each a 2-byte little-endian length and that many bytes.
// Invariants: nothing crashes, hangs or reads out of bounds; a rejected delta leaves the held
// patch bit for bit as it was and is counted under exactly one reason; an applied delta leaves a
// patch the full decoder would accept (same geometry, utime increased, every valid cell a height
// within kMaxAbsHeightM or UNKNOWN_HEIGHT).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <memory>
#include <polibot/terrain_patch_delta_t.hpp>
#include <polibot/terrain_patch_t.hpp>
#include <vector>

#include "polibot/msgs/terrain_patch.hpp"

namespace {
using polibot::msgs::TerrainPatchDecoder;

struct Rig {
  std::vector<uint8_t> keyframe;
  std::unique_ptr<polibot::terrain_patch_t> before = std::make_unique<polibot::terrain_patch_t>();
  std::vector<uint8_t> buf = std::vector<uint8_t>(8 + 65536);
  Rig() {
    std::vector<float> h(160 * 160);
    for (int i = 0; i < 160 * 160; ++i) h[i] = 0.001f * static_cast<float>((i * 37) % 1000);
    keyframe = polibot::msgs::encode_terrain_patch(1000000, 0.0, 0.0, 0.25, 160, 160, h.data());
  }
};

Rig& rig() {
  static Rig r;
  return r;
}

int64_t total_rejected(const TerrainPatchDecoder& d) {
  int64_t n = 0;
  for (int i = 0; i < TerrainPatchDecoder::kRejectCount; ++i)
    n += d.deltas_rejected(static_cast<TerrainPatchDecoder::DeltaReject>(i));
  return n;
}

// Bit for bit (fields, not the struct's padding).
bool same(const polibot::terrain_patch_t& a, const polibot::terrain_patch_t& b) {
  return a.utime == b.utime && std::memcmp(a.origin_m, b.origin_m, sizeof a.origin_m) == 0 &&
         std::memcmp(&a.resolution_m, &b.resolution_m, sizeof a.resolution_m) == 0 &&
         a.rows == b.rows && a.cols == b.cols &&
         std::memcmp(a.height_m, b.height_m, sizeof a.height_m) == 0;
}

void check_valid(const polibot::terrain_patch_t& m) {
  if (m.rows != 160 || m.cols != 160 || m.resolution_m != 0.25) __builtin_trap();
  for (int r = 0; r < m.rows; ++r)
    for (int c = 0; c < m.cols; ++c) {
      const float h = m.height_m[r][c];
      if (h != polibot::msgs::kUnknownHeight &&
          !(std::fabs(h) <= TerrainPatchDecoder::kMaxAbsHeightM))
        __builtin_trap();
    }
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1 || size > 300000) return 0;
  Rig& r = rig();
  static TerrainPatchDecoder dec;
  static int64_t applied_at_keyframe = -1;  // the keyframe is decoded again only after a change
  if (dec.deltas_applied() != applied_at_keyframe) {
    if (!dec.decode(r.keyframe.data(), static_cast<int>(r.keyframe.size()))) __builtin_trap();
    applied_at_keyframe = dec.deltas_applied();
  }
  const bool hash = (data[0] & 1) != 0;
  size_t pos = 1;
  for (int k = 0; k < 16 && pos + 2 <= size; ++k) {
    size_t n = data[pos] | (static_cast<size_t>(data[pos + 1]) << 8);
    pos += 2;
    n = std::min(n, size - pos);
    int len = 0;
    if (hash) {
      const int64_t h = polibot::terrain_patch_delta_t::getHash();
      for (int i = 0; i < 8; ++i)
        r.buf[i] = static_cast<uint8_t>(static_cast<uint64_t>(h) >> (56 - 8 * i));
      len = 8;
    }
    std::memcpy(r.buf.data() + len, data + pos, n);
    len += static_cast<int>(n);
    pos += n;
    *r.before = dec.msg();
    const int64_t rejected = total_rejected(dec), applied = dec.deltas_applied();
    // Bytes in a vector of exactly the message's size: ASan sees any read beyond it.
    const std::vector<uint8_t> msg(r.buf.begin(), r.buf.begin() + len);
    const bool ok = dec.decode_delta(msg.data(), len);
    if (ok) {
      if (dec.deltas_applied() != applied + 1 || total_rejected(dec) != rejected) __builtin_trap();
      if (dec.msg().utime <= r.before->utime) __builtin_trap();
      check_valid(dec.msg());
    } else {
      if (dec.deltas_applied() != applied || total_rejected(dec) != rejected + 1) __builtin_trap();
      if (!same(*r.before, dec.msg())) __builtin_trap();
    }
  }
  return 0;
}
