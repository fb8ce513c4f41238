// POLIBOT_TERRAIN_PATCH_DELTA (onboard/msgs terrain_patch.hpp): TerrainPatchDeltaEncoder decides
// keyframe or delta, TerrainPatchDecoder rebuilds the full patch from both bit for bit; every
// reason a delta is rejected leaves the held patch as it was and is counted; encode and
// decode_delta allocate nothing in steady state.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <memory>
#include <polibot/terrain_patch_delta_t.hpp>
#include <polibot/terrain_patch_t.hpp>
#include <set>
#include <string>
#include <vector>

#include "polibot/core/alloc_counter.hpp"
#include "polibot/msgs/channels.hpp"
#include "polibot/msgs/terrain_patch.hpp"

namespace msgs = polibot::msgs;
using msgs::TerrainPatchDecoder;
using msgs::TerrainPatchDeltaEncoder;
using polibot::terrain_patch_delta_t;
using polibot::terrain_patch_t;

namespace {
constexpr int kCells = msgs::kPatchMaxCells;
constexpr double kRes = 0.25;
constexpr int64_t kPeriodUs = 500000;  // 2 Hz, as the simulator

template <class M>
std::vector<uint8_t> bytes_of(const M& m) {
  std::vector<uint8_t> b(m.getEncodedSize());
  m.encode(b.data(), 0, static_cast<int>(b.size()));
  return b;
}

// Bit for bit: every field and every cell (not the struct's padding).
bool same(const terrain_patch_t& a, const terrain_patch_t& b) {
  return a.utime == b.utime && std::memcmp(a.origin_m, b.origin_m, sizeof a.origin_m) == 0 &&
         std::memcmp(&a.resolution_m, &b.resolution_m, sizeof a.resolution_m) == 0 &&
         a.rows == b.rows && a.cols == b.cols &&
         std::memcmp(a.height_m, b.height_m, sizeof a.height_m) == 0;
}

// A world of heights on a global grid of kRes cells, 400 x 400 (beyond: never seen), that a
// sender perceives through a window of rows x cols cells whose cell (0, 0) is global (gr, gc).
struct World {
  std::vector<float> h = std::vector<float>(400 * 400);
  World() {
    for (int r = 0; r < 400; ++r)
      for (int c = 0; c < 400; ++c)
        h[r * 400 + c] = static_cast<float>(0.3 * std::sin(0.05 * r) * std::cos(0.07 * c) +
                                            0.001 * ((r * 31 + c * 17) % 97));
  }
  float at(int r, int c) const {
    return r >= 0 && r < 400 && c >= 0 && c < 400 ? h[r * 400 + c] : msgs::kUnknownHeight;
  }
};

// The sender's full patch of the window at global cell (gr, gc).
struct Sender {
  msgs::TerrainPatchWriter w;
  explicit Sender(int rows = kCells, int cols = kCells, double res = kRes) {
    w.reset(rows, cols, res);
  }
  const terrain_patch_t& patch(const World& world, int64_t t, int gr, int gc) {
    for (int r = 0; r < w.rows(); ++r)
      for (int c = 0; c < w.cols(); ++c) w.row(r)[c] = world.at(gr + r, gc + c);
    return w.stamp(t, gc * kRes, gr * kRes);
  }
};

// Sends full through the encoder to dec on the channel the encoder picked; true: was a delta.
bool send(TerrainPatchDeltaEncoder& enc, const terrain_patch_t& full, TerrainPatchDecoder& dec) {
  if (enc.encode(full)) {
    const auto b = bytes_of(enc.delta());
    EXPECT_TRUE(dec.decode_channel(msgs::kTerrainPatchDelta, b.data(), static_cast<int>(b.size())));
    return true;
  }
  const auto b = bytes_of(full);
  EXPECT_TRUE(dec.decode_channel(msgs::kTerrainPatch, b.data(), static_cast<int>(b.size())));
  return false;
}

int64_t all_rejected(const TerrainPatchDecoder& d) { return d.deltas_rejected(); }
}  // namespace

// 60 s at 2 Hz: the window moves by 0..3 cells in every direction, a rock appears, cells become
// unseen, single cells change, a NaN cell comes and goes; keyframes every 5 s. Every patch the
// decoder holds equals the full patch decoded directly.
TEST(TerrainPatchDelta, RoundTripIsBitIdenticalToTheFullPatches) {
  World world;
  Sender sender;
  TerrainPatchDeltaEncoder enc(5000000);
  TerrainPatchDecoder dec, ref;
  const int moves[][2] = {{0, 0}, {1, 0}, {0, 1}, {1, 1}, {-1, 0}, {0, -2}, {3, -1}, {0, 0}};
  int gr = 100, gc = 100;
  for (int i = 0; i < 120; ++i) {
    const int64_t t = 1000000 + i * kPeriodUs;
    gr += moves[i % 8][0];
    gc += moves[i % 8][1];
    if (i == 30)  // a rock the sender now sees
      for (int r = 0; r < 6; ++r)
        for (int c = 0; c < 6; ++c) world.h[(gr + 80 + r) * 400 + gc + 90 + c] += 0.4f;
    if (i % 7 == 3) world.h[(gr + 20) * 400 + gc + 20] += 0.01f;  // one cell refined
    const terrain_patch_t& full = sender.patch(world, t, gr, gc);
    if (i >= 50 && i < 60)  // a shadow: 3 rows unseen
      for (int r = 40; r < 43; ++r)
        std::fill(sender.w.row(r), sender.w.row(r) + kCells, msgs::kUnknownHeight);
    if (i == 73) sender.w.row(5)[5] = std::numeric_limits<float>::quiet_NaN();
    send(enc, full, dec);
    const auto b = bytes_of(full);
    ASSERT_TRUE(ref.decode(b.data(), static_cast<int>(b.size())));
    ASSERT_TRUE(same(dec.msg(), ref.msg())) << "patch " << i;
  }
  EXPECT_EQ(all_rejected(dec), 0);
  EXPECT_EQ(enc.keyframes() + enc.deltas(), 120);
  EXPECT_GE(enc.keyframes(), 12);  // every 5 s, and the patches with a NaN changed cell
  EXPECT_LE(enc.keyframes(), 16);
  EXPECT_EQ(dec.deltas_applied(), enc.deltas());
}

// The rebuilt patch includes what the full decoder does to bad heights: the NaN cell of a
// keyframe is unknown in the deltas built on it.
TEST(TerrainPatchDelta, SanitizedCellsOfTheKeyframeStaySanitized) {
  World world;
  Sender sender;
  TerrainPatchDeltaEncoder enc(5000000);
  TerrainPatchDecoder dec, ref;
  for (int i = 0; i < 4; ++i) {
    const terrain_patch_t& full = sender.patch(world, 1000000 + i * kPeriodUs, 50, 50 + i);
    sender.w.row(10)[10 - i] = std::numeric_limits<float>::infinity();  // same world cell
    EXPECT_EQ(send(enc, full, dec), i > 0);
    const auto b = bytes_of(full);
    ASSERT_TRUE(ref.decode(b.data(), static_cast<int>(b.size())));
    EXPECT_TRUE(same(dec.msg(), ref.msg())) << i;
    EXPECT_EQ(dec.msg().height_m[10][10 - i], msgs::kUnknownHeight);
  }
}

TEST(TerrainPatchDelta, KeyframeEveryPeriodOfPatchTime) {
  World world;
  Sender sender;
  TerrainPatchDeltaEncoder enc(2000000);  // 2 s: every 4th patch
  std::vector<bool> delta;
  for (int i = 0; i < 12; ++i)
    delta.push_back(enc.encode(sender.patch(world, i * kPeriodUs, 0, i)));
  const std::vector<bool> expected = {false, true, true,  true, false, true,
                                      true,  true, false, true, true,  true};
  EXPECT_EQ(delta, expected);
  EXPECT_EQ(enc.keyframes(), 3);
  EXPECT_EQ(enc.deltas(), 9);
}

// Readers that start with the sender get a full patch as soon as they listen during the startup
// time; the periodic keyframes count from the last of them.
TEST(TerrainPatchDelta, EveryPatchOfTheStartupTimeIsAKeyframe) {
  World world;
  Sender sender;
  TerrainPatchDeltaEncoder enc(2000000, 1500000);  // 1.5 s startup, then every 2 s
  std::vector<bool> delta;
  for (int i = 0; i < 10; ++i)
    delta.push_back(enc.encode(sender.patch(world, 1000000 + i * kPeriodUs, 0, i)));
  const std::vector<bool> expected = {false, false, false, true, true,
                                      true,  false, true,  true, true};
  EXPECT_EQ(delta, expected);
}

TEST(TerrainPatchDelta, PeriodZeroSendsFullPatchesOnly) {
  World world;
  Sender sender;
  TerrainPatchDeltaEncoder enc(0);
  for (int i = 0; i < 5; ++i) EXPECT_FALSE(enc.encode(sender.patch(world, i * kPeriodUs, 0, 0)));
  EXPECT_EQ(enc.keyframes(), 5);
  EXPECT_EQ(enc.deltas(), 0);
}

TEST(TerrainPatchDelta, UnchangedPatchIsAnEmptyDelta) {
  World world;
  Sender sender;
  TerrainPatchDeltaEncoder enc(5000000);
  enc.encode(sender.patch(world, 0, 10, 10));
  ASSERT_TRUE(enc.encode(sender.patch(world, kPeriodUs, 10, 10)));
  EXPECT_EQ(enc.delta().n_runs, 0);
  EXPECT_EQ(enc.delta().n_values, 0);
  EXPECT_LT(bytes_of(enc.delta()).size(), 100u);
}

// A moved window carries only the cells that entered it: one new column of 160 cells is one run
// per row (not adjacent in row-major order), 160 values.
TEST(TerrainPatchDelta, MovedWindowCarriesOnlyTheEnteringCells) {
  World world;
  Sender sender;
  TerrainPatchDeltaEncoder enc(5000000);
  enc.encode(sender.patch(world, 0, 10, 10));
  ASSERT_TRUE(enc.encode(sender.patch(world, kPeriodUs, 10, 11)));
  EXPECT_EQ(enc.delta().shift_cols, 1);
  EXPECT_EQ(enc.delta().shift_rows, 0);
  EXPECT_EQ(enc.delta().n_values, kCells);
  EXPECT_EQ(enc.delta().n_runs, kCells);
  EXPECT_LT(bytes_of(enc.delta()).size(), 2500u);  // vs 102 kB for the full patch
}

// The sliced form (begin, then advance(rows) until true) makes the same decision and the same
// delta as encode() for every patch of a moving window with changes, a NaN cell (a keyframe) and
// a window that jumps (a keyframe), whatever the slice: 1, 7 or 50 rows per call.
TEST(TerrainPatchDelta, SlicedEncodeMatchesEncodeBitForBit) {
  for (const int slice : {1, 7, 50}) {
    World world;
    Sender sender;
    TerrainPatchDeltaEncoder whole(5000000), sliced(5000000);
    int deltas = 0;
    for (int i = 0; i < 30; ++i) {
      world.h[(20 + i) * 400 + 60] += 0.05f;
      const int gc = i == 17 ? 200 : 10 + i;  // a jump: more than a quarter of the cells change
      auto full = std::make_unique<terrain_patch_t>(sender.patch(world, i * kPeriodUs, 10, gc));
      if (i == 9) full->height_m[5][5] = std::numeric_limits<float>::quiet_NaN();
      const bool d_whole = whole.encode(*full);
      sliced.begin(*full);
      int calls = 1;
      while (!sliced.advance(slice)) ++calls;
      ASSERT_EQ(sliced.is_delta(), d_whole) << "slice " << slice << " patch " << i;
      if (d_whole) {
        EXPECT_EQ(bytes_of(sliced.delta()), bytes_of(whole.delta())) << "patch " << i;
        ++deltas;
      }
      EXPECT_GE(calls, kCells / slice) << "slice " << slice;  // it did work in slices
    }
    EXPECT_EQ(sliced.keyframes(), whole.keyframes());
    EXPECT_EQ(sliced.deltas(), whole.deltas());
    EXPECT_GT(deltas, 20);
    EXPECT_GE(whole.keyframes(), 4);  // first, NaN, jump, period
  }
}

// The cases in which the encoder sends a keyframe instead of a delta.
struct KeyframeCase {
  const char* name;
  std::function<void(terrain_patch_t&)> change;  // applied to a copy of the second patch
};
class DeltaEncoderKeyframe : public ::testing::TestWithParam<KeyframeCase> {};

TEST_P(DeltaEncoderKeyframe, SendsAKeyframe) {
  World world;
  Sender sender;
  TerrainPatchDeltaEncoder enc(5000000);
  enc.encode(sender.patch(world, 0, 10, 10));
  auto next = std::make_unique<terrain_patch_t>(sender.patch(world, kPeriodUs, 10, 11));
  GetParam().change(*next);
  EXPECT_FALSE(enc.encode(*next));
  EXPECT_EQ(enc.keyframes(), 2);
  EXPECT_EQ(enc.deltas(), 0);
}

INSTANTIATE_TEST_SUITE_P(
    TerrainPatchDelta, DeltaEncoderKeyframe,
    ::testing::Values(
        KeyframeCase{"NonIntegerShift", [](terrain_patch_t& p) { p.origin_m[0] += 0.1; }},
        KeyframeCase{"ResolutionChanged", [](terrain_patch_t& p) { p.resolution_m = 0.5; }},
        KeyframeCase{"SizeChanged", [](terrain_patch_t& p) { p.rows = 100; }},
        KeyframeCase{"TimeWentBackwards", [](terrain_patch_t& p) { p.utime = -1; }},
        KeyframeCase{"SameTime", [](terrain_patch_t& p) { p.utime = 0; }},
        KeyframeCase{
            "NaNChangedHeight",
            [](terrain_patch_t& p) { p.height_m[3][3] = std::numeric_limits<float>::quiet_NaN(); }},
        KeyframeCase{"AbsurdChangedHeight", [](terrain_patch_t& p) { p.height_m[3][3] = 2e5f; }},
        KeyframeCase{"MoreThanAQuarterChanged",
                     [](terrain_patch_t& p) {
                       for (int r = 0; r < 41; ++r)
                         for (int c = 0; c < kCells; ++c) p.height_m[r][c] += 1.0f;
                     }},
        KeyframeCase{
            "NonFiniteOrigin",
            [](terrain_patch_t& p) { p.origin_m[1] = std::numeric_limits<double>::infinity(); }}),
    [](const ::testing::TestParamInfo<KeyframeCase>& i) { return std::string(i.param.name); });

namespace {
// A decoder holding a keyframe, and a valid delta on it (window moved by (1, -2), a few changed
// cells in three runs) as a struct to spoil and send.
struct DeltaRig {
  World world;
  Sender sender;
  TerrainPatchDeltaEncoder enc{5000000};
  TerrainPatchDecoder dec;
  std::unique_ptr<terrain_patch_delta_t> delta = std::make_unique<terrain_patch_delta_t>();
  std::unique_ptr<terrain_patch_t> held = std::make_unique<terrain_patch_t>();
  DeltaRig() {
    const terrain_patch_t& k = sender.patch(world, 1000000, 100, 100);
    EXPECT_FALSE(enc.encode(k));
    const auto kb = bytes_of(k);
    EXPECT_TRUE(dec.decode_channel(msgs::kTerrainPatch, kb.data(), static_cast<int>(kb.size())));
    world.h[(101 + 50) * 400 + 98 + 60] += 0.2f;
    world.h[(101 + 50) * 400 + 98 + 61] += 0.2f;
    world.h[(101 + 90) * 400 + 98 + 3] -= 0.2f;
    EXPECT_TRUE(enc.encode(sender.patch(world, 1000000 + kPeriodUs, 101, 98)));
    *delta = enc.delta();
    *held = dec.msg();
  }
  bool send_bytes(const std::vector<uint8_t>& b) {
    return dec.decode_channel(msgs::kTerrainPatchDelta, b.data(), static_cast<int>(b.size()));
  }
  bool send_delta() { return send_bytes(bytes_of(*delta)); }
};

// Big-endian int32 at a byte offset of an encoded message.
void put_be_i32(std::vector<uint8_t>& b, size_t at, int32_t v) {
  const uint32_t u = static_cast<uint32_t>(v);
  for (int i = 0; i < 4; ++i) b[at + i] = static_cast<uint8_t>(u >> (24 - 8 * i));
}
// Offset of n_runs in an encoded terrain_patch_delta_t: fingerprint, utime, base_utime, origin,
// resolution, 4 int16.
constexpr size_t kNRunsAt = 8 + 8 + 8 + 16 + 8 + 8;
}  // namespace

TEST(TerrainPatchDelta, ValidDeltaOfTheRigApplies) {
  DeltaRig rig;
  // Entering: the top row (160 cells, one run) and the 2 left columns of the other 159 rows (a
  // run per row); changed: 2 adjacent cells (one run) and one more.
  EXPECT_EQ(rig.delta->shift_rows, 1);
  EXPECT_EQ(rig.delta->shift_cols, -2);
  EXPECT_EQ(rig.delta->n_runs, 1 + 159 + 1 + 1);
  EXPECT_EQ(rig.delta->n_values, kCells + 159 * 2 + 2 + 1);
  EXPECT_TRUE(rig.send_delta());
  EXPECT_EQ(rig.dec.deltas_applied(), 1);
  EXPECT_EQ(rig.dec.msg().utime, 1000000 + kPeriodUs);
}

// Every way a delta is rejected: the held patch stays bit for bit, only that reason counts.
struct RejectCase {
  const char* name;
  TerrainPatchDecoder::DeltaReject reason;
  std::function<bool(DeltaRig&)> send;  // spoils and sends; returns decode_channel's result
};
class DeltaRejectReason : public ::testing::TestWithParam<RejectCase> {};

TEST_P(DeltaRejectReason, LeavesTheHeldPatchAndCountsTheReason) {
  DeltaRig rig;
  EXPECT_FALSE(GetParam().send(rig));
  EXPECT_TRUE(same(rig.dec.msg(), *rig.held));
  for (int r = 0; r < TerrainPatchDecoder::kRejectCount; ++r)
    EXPECT_EQ(rig.dec.deltas_rejected(static_cast<TerrainPatchDecoder::DeltaReject>(r)),
              r == GetParam().reason ? 1 : 0)
        << TerrainPatchDecoder::delta_counter_name(r + 1);
  EXPECT_EQ(rig.dec.deltas_applied(), 0);
  EXPECT_EQ(rig.dec.deltas_rejected(), 1);
}

namespace {
using R = TerrainPatchDecoder;
bool spoil(DeltaRig& rig, const std::function<void(terrain_patch_delta_t&)>& f) {
  f(*rig.delta);
  return rig.send_delta();
}
bool spoil_bytes(DeltaRig& rig, const std::function<void(std::vector<uint8_t>&)>& f) {
  auto b = bytes_of(*rig.delta);
  f(b);
  return rig.send_bytes(b);
}
// Two runs become [a, a + la) and [b, b + lb), values resized to match.
void set_runs(terrain_patch_delta_t& d, int a, int la, int b, int lb) {
  d.n_runs = 2;
  d.run_start = {a, b};
  d.run_length = {la, lb};
  d.n_values = la + lb;
  d.height_m.assign(d.n_values, 0.1f);
}
}  // namespace

INSTANTIATE_TEST_SUITE_P(
    TerrainPatchDelta, DeltaRejectReason,
    ::testing::Values(
        RejectCase{"NoPatchHeld", R::kRejectNoBase,
                   [](DeltaRig& rig) {
                     rig.dec = TerrainPatchDecoder();  // a reader that started after the keyframe
                     *rig.held = rig.dec.msg();
                     return rig.send_delta();
                   }},
        RejectCase{"LostPreviousDelta", R::kRejectNoBase,
                   [](DeltaRig& rig) {
                     // the next delta is built on the patch of the one the decoder never got
                     EXPECT_TRUE(rig.enc.encode(
                         rig.sender.patch(rig.world, 1000000 + 2 * kPeriodUs, 102, 98)));
                     return rig.send_bytes(bytes_of(rig.enc.delta()));
                   }},
        RejectCase{"NotAfterTheHeldPatch", R::kRejectOutOfOrder,
                   [](DeltaRig& rig) {
                     return spoil(rig, [](terrain_patch_delta_t& d) { d.utime = d.base_utime; });
                   }},
        RejectCase{"RowsDiffer", R::kRejectGeometry,
                   [](DeltaRig& rig) {
                     return spoil(rig, [](terrain_patch_delta_t& d) { d.rows = 100; });
                   }},
        RejectCase{"ResolutionDiffers", R::kRejectGeometry,
                   [](DeltaRig& rig) {
                     return spoil(rig, [](terrain_patch_delta_t& d) { d.resolution_m = 0.5; });
                   }},
        RejectCase{"OriginNotBasePlusShift", R::kRejectShift,
                   [](DeltaRig& rig) {
                     return spoil(rig, [](terrain_patch_delta_t& d) { d.origin_m[0] += 0.1; });
                   }},
        RejectCase{"ShiftDisagreesWithOrigin", R::kRejectShift,
                   [](DeltaRig& rig) {
                     return spoil(rig, [](terrain_patch_delta_t& d) { d.shift_rows += 1; });
                   }},
        RejectCase{"OriginNaN", R::kRejectShift,
                   [](DeltaRig& rig) {
                     return spoil(rig, [](terrain_patch_delta_t& d) {
                       d.origin_m[1] = std::numeric_limits<double>::quiet_NaN();
                     });
                   }},
        RejectCase{"RunsOverlap", R::kRejectRuns,
                   [](DeltaRig& rig) {
                     return spoil(rig, [](terrain_patch_delta_t& d) { set_runs(d, 10, 5, 14, 2); });
                   }},
        RejectCase{"RunsUnordered", R::kRejectRuns,
                   [](DeltaRig& rig) {
                     return spoil(rig,
                                  [](terrain_patch_delta_t& d) { set_runs(d, 100, 5, 10, 2); });
                   }},
        RejectCase{"RunBeyondTheWindow", R::kRejectRuns,
                   [](DeltaRig& rig) {
                     return spoil(rig, [](terrain_patch_delta_t& d) {
                       set_runs(d, 10, 5, kCells * kCells - 2, 3);
                     });
                   }},
        RejectCase{"RunOfLengthZero", R::kRejectRuns,
                   [](DeltaRig& rig) {
                     return spoil(rig, [](terrain_patch_delta_t& d) { set_runs(d, 10, 0, 20, 2); });
                   }},
        RejectCase{"NegativeRunStart", R::kRejectRuns,
                   [](DeltaRig& rig) {
                     return spoil(rig, [](terrain_patch_delta_t& d) { set_runs(d, -4, 2, 20, 2); });
                   }},
        RejectCase{"LengthsDisagreeWithValues", R::kRejectRuns,
                   [](DeltaRig& rig) {
                     return spoil(rig, [](terrain_patch_delta_t& d) {
                       set_runs(d, 10, 2, 20, 2);
                       d.n_values = 5;
                       d.height_m.push_back(0.1f);
                     });
                   }},
        RejectCase{"NaNHeight", R::kRejectHeight,
                   [](DeltaRig& rig) {
                     return spoil(rig, [](terrain_patch_delta_t& d) {
                       d.height_m[1] = std::numeric_limits<float>::quiet_NaN();
                     });
                   }},
        RejectCase{"InfiniteHeight", R::kRejectHeight,
                   [](DeltaRig& rig) {
                     return spoil(rig, [](terrain_patch_delta_t& d) {
                       d.height_m.back() = -std::numeric_limits<float>::infinity();
                     });
                   }},
        RejectCase{"AbsurdHeight", R::kRejectHeight,
                   [](DeltaRig& rig) {
                     return spoil(rig, [](terrain_patch_delta_t& d) { d.height_m[0] = 2e5f; });
                   }},
        RejectCase{"TruncatedBytes", R::kRejectDecode,
                   [](DeltaRig& rig) {
                     return spoil_bytes(rig, [](std::vector<uint8_t>& b) { b.pop_back(); });
                   }},
        RejectCase{"TrailingByte", R::kRejectDecode,
                   [](DeltaRig& rig) {
                     return spoil_bytes(rig, [](std::vector<uint8_t>& b) { b.push_back(0); });
                   }},
        RejectCase{"ShorterThanTheHeader", R::kRejectDecode,
                   [](DeltaRig& rig) {
                     return spoil_bytes(rig, [](std::vector<uint8_t>& b) { b.resize(20); });
                   }},
        RejectCase{"WrongFingerprint", R::kRejectDecode,
                   [](DeltaRig& rig) {
                     return spoil_bytes(rig, [](std::vector<uint8_t>& b) { b[0] ^= 0x40; });
                   }},
        RejectCase{"RunCountBeyondMax", R::kRejectDecode,
                   [](DeltaRig& rig) {
                     return spoil_bytes(rig, [](std::vector<uint8_t>& b) {
                       put_be_i32(b, kNRunsAt, terrain_patch_delta_t::MAX_RUNS + 1);
                     });
                   }},
        RejectCase{"NegativeValueCount", R::kRejectDecode,
                   [](DeltaRig& rig) {
                     return spoil_bytes(
                         rig, [](std::vector<uint8_t>& b) { put_be_i32(b, kNRunsAt + 4, -1); });
                   }},
        RejectCase{"NullData", R::kRejectDecode,
                   [](DeltaRig& rig) { return rig.dec.decode_delta(nullptr, 0); }}),
    [](const ::testing::TestParamInfo<RejectCase>& i) { return std::string(i.param.name); });

// After a lost delta every delta is rejected (no base) until the next keyframe, which the
// decoder takes; the deltas after it apply again.
TEST(TerrainPatchDelta, KeyframeAfterALostDeltaRecovers) {
  World world;
  Sender sender;
  TerrainPatchDeltaEncoder enc(2000000);
  TerrainPatchDecoder dec, ref;
  for (int i = 0; i < 10; ++i) {
    const terrain_patch_t& full = sender.patch(world, i * kPeriodUs, 20, 20 + i);
    const bool delta = enc.encode(full);
    const auto b = delta ? bytes_of(enc.delta()) : bytes_of(full);
    if (i == 1) continue;  // lost
    dec.decode_channel(delta ? msgs::kTerrainPatchDelta : msgs::kTerrainPatch, b.data(),
                       static_cast<int>(b.size()));
    const auto fb = bytes_of(full);
    ASSERT_TRUE(ref.decode(fb.data(), static_cast<int>(fb.size())));
    EXPECT_EQ(same(dec.msg(), ref.msg()), i == 0 || i >= 4) << i;
  }
  EXPECT_EQ(dec.deltas_rejected(TerrainPatchDecoder::kRejectNoBase), 2);  // patches 2 and 3
  EXPECT_EQ(dec.deltas_applied(), 4);  // 5, 6, 7 and 9 (0, 4 and 8 are keyframes)
}

TEST(TerrainPatchDelta, OtherChannelsAreNotPatches) {
  TerrainPatchDecoder dec;
  const uint8_t junk[4] = {1, 2, 3, 4};
  EXPECT_FALSE(dec.decode_channel(msgs::kPose, junk, 4));
  EXPECT_FALSE(TerrainPatchDecoder::is_patch_channel(msgs::kPose));
  EXPECT_TRUE(TerrainPatchDecoder::is_patch_channel(msgs::kTerrainPatch));
  EXPECT_TRUE(TerrainPatchDecoder::is_patch_channel(msgs::kTerrainPatchDelta));
  EXPECT_EQ(dec.deltas_rejected(), 0);
}

TEST(TerrainPatchDelta, CounterNamesAreDistinctAndMatchTheValues) {
  DeltaRig rig;
  rig.send_delta();
  rig.send_delta();  // again: out of order
  std::set<std::string> names;
  for (int i = 0; i < TerrainPatchDecoder::kNumDeltaCounters; ++i) {
    const std::string n = TerrainPatchDecoder::delta_counter_name(i);
    EXPECT_EQ(n.rfind("patch_delta", 0), 0u) << n;
    names.insert(n);
  }
  EXPECT_EQ(names.size(), static_cast<size_t>(TerrainPatchDecoder::kNumDeltaCounters));
  EXPECT_STREQ(TerrainPatchDecoder::delta_counter_name(0), "patch_deltas_applied");
  EXPECT_EQ(rig.dec.delta_counter_value(0), 1);
  EXPECT_STREQ(TerrainPatchDecoder::delta_counter_name(1 + TerrainPatchDecoder::kRejectOutOfOrder),
               "patch_delta_rejected_out_of_order");
  EXPECT_EQ(rig.dec.delta_counter_value(1 + TerrainPatchDecoder::kRejectOutOfOrder), 1);
}

// The simulator's and a node's steady state: encode (moving window, changes) and decode_delta
// allocate nothing once warm.
TEST(TerrainPatchDelta, EncodeDoesNotAllocateInSteadyState) {
  World world;
  Sender sender;
  TerrainPatchDeltaEncoder enc(5000000);
  for (int i = 0; i < 3; ++i) enc.encode(sender.patch(world, i * kPeriodUs, 10, 10 + i));
  polibot::core::AllocationScope scope;
  int deltas = 0;
  for (int i = 3; i < 40; ++i) {
    world.h[(10 + i) * 400 + 50] += 0.05f;
    deltas += enc.encode(sender.patch(world, i * kPeriodUs, 10 + i % 3, 10 + i));
  }
  EXPECT_EQ(scope.allocations(), 0u);
  EXPECT_GT(deltas, 25);
}

TEST(TerrainPatchDelta, DecodeDeltaDoesNotAllocateInSteadyState) {
  World world;
  Sender sender;
  TerrainPatchDeltaEncoder enc(60000000);
  TerrainPatchDecoder dec;
  std::vector<std::vector<uint8_t>> msgs_in;  // encoded before counting (encoding allocates)
  std::vector<bool> is_delta;
  for (int i = 0; i < 40; ++i) {
    world.h[(10 + i) * 400 + 50] += 0.05f;
    const terrain_patch_t& full = sender.patch(world, i * kPeriodUs, 10 + i % 3, 10 + i);
    is_delta.push_back(enc.encode(full));
    msgs_in.push_back(is_delta.back() ? bytes_of(enc.delta()) : bytes_of(full));
  }
  for (int i = 0; i < 3; ++i)  // warm up
    dec.decode_channel(is_delta[i] ? msgs::kTerrainPatchDelta : msgs::kTerrainPatch,
                       msgs_in[i].data(), static_cast<int>(msgs_in[i].size()));
  polibot::core::AllocationScope scope;
  int applied = 0;
  for (int i = 3; i < 40; ++i)
    applied += dec.decode_channel(is_delta[i] ? msgs::kTerrainPatchDelta : msgs::kTerrainPatch,
                                  msgs_in[i].data(), static_cast<int>(msgs_in[i].size()));
  EXPECT_EQ(scope.allocations(), 0u);
  EXPECT_EQ(applied, 37);
  EXPECT_EQ(dec.deltas_applied(), 39);
}
