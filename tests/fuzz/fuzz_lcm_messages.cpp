// LCM decoders of every type the onboard processes read (POLIBOT_POSE, POLIBOT_TERRAIN_PATCH and
// POLIBOT_TERRAIN_PATCH_DELTA via the shared validating decoder, POLIBOT_TERRAIN, POLIBOT_CLOCK)
// and the ones tools read from logs (sensor_summary_t, drive_command_t, path_t,
// sim_ground_truth_t). The first byte picks the type; the rest is the encoded message (often
// starting with the right fingerprint, so decoding gets past the hash check). Decoded the way the
// processes decode them (core::decode_lcm: lcm-gen's string decode throws on a length of 0).
#include <memory>
#include <polibot/clock_t.hpp>
#include <polibot/drive_command_t.hpp>
#include <polibot/health_t.hpp>
#include <polibot/odometry_state_t.hpp>
#include <polibot/planner_status_t.hpp>
#include <polibot/suspension_state_t.hpp>
#include <polibot/path_t.hpp>
#include <polibot/pose_t.hpp>
#include <polibot/sensor_summary_t.hpp>
#include <polibot/sim_ground_truth_t.hpp>
#include <polibot/terrain_class_t.hpp>
#include <vector>

#include "polibot/core/lcm_decode.hpp"
#include "polibot/msgs/terrain_patch.hpp"

namespace {
template <class M>
void decode_as(const uint8_t* d, size_t n, bool with_hash) {
  static auto msg = std::make_unique<M>();
  if (!with_hash) {
    polibot::core::decode_lcm(*msg, d, static_cast<int>(n));
    return;
  }
  // Prefix the right fingerprint so the fuzzer explores the fields, not the hash.
  std::vector<uint8_t> buf(8 + n);
  const int64_t h = M::getHash();
  for (int i = 0; i < 8; ++i)
    buf[i] = static_cast<uint8_t>(static_cast<uint64_t>(h) >> (56 - 8 * i));
  std::copy(d, d + n, buf.begin() + 8);
  polibot::core::decode_lcm(*msg, buf.data(), static_cast<int>(buf.size()));
}
// With the fingerprint prefixed, decoded only when the string lengths pass the pre-check.
template <class M>
void checked_as(const uint8_t* d, size_t n, bool (*strings_ok)(const uint8_t*, int)) {
  static auto msg = std::make_unique<M>();
  std::vector<uint8_t> buf(8 + n);
  const int64_t h = M::getHash();
  for (int i = 0; i < 8; ++i)
    buf[i] = static_cast<uint8_t>(static_cast<uint64_t>(h) >> (56 - 8 * i));
  std::copy(d, d + n, buf.begin() + 8);
  if (strings_ok(buf.data(), static_cast<int>(buf.size())))
    polibot::core::decode_lcm(*msg, buf.data(), static_cast<int>(buf.size()));
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1 || size > 300000) return 0;
  const uint8_t sel = data[0];
  const uint8_t* d = data + 1;
  const size_t n = size - 1;
  const bool hash = (sel & 0x80) != 0;
  switch (sel & 0x0F) {
    case 0:
      decode_as<polibot::pose_t>(d, n, hash);
      break;
    case 1: {
      static polibot::msgs::TerrainPatchDecoder patch;
      if (hash) {
        std::vector<uint8_t> buf(8 + n);
        const int64_t h = polibot::terrain_patch_t::getHash();
        for (int i = 0; i < 8; ++i)
          buf[i] = static_cast<uint8_t>(static_cast<uint64_t>(h) >> (56 - 8 * i));
        std::copy(d, d + n, buf.begin() + 8);
        patch.decode(buf.data(), static_cast<int>(buf.size()));
      } else {
        patch.decode(d, static_cast<int>(n));
      }
      break;
    }
    case 2: {  // as the planner decodes POLIBOT_TERRAIN: string lengths pre-checked
      std::vector<uint8_t> buf(8 + n);
      const int64_t h = polibot::terrain_class_t::getHash();
      for (int i = 0; i < 8; ++i)
        buf[i] = static_cast<uint8_t>(static_cast<uint64_t>(h) >> (56 - 8 * i));
      std::copy(d, d + n, buf.begin() + 8);
      static polibot::terrain_class_t t;
      if (polibot::core::terrain_class_strings_ok(buf.data(), static_cast<int>(buf.size())))
        polibot::core::decode_lcm(t, buf.data(), static_cast<int>(buf.size()));
      break;
    }
    case 12: {  // POLIBOT_TERRAIN_PATCH_DELTA through the same decoder (no base held, or the
                // patch case 1 left: most deltas are rejected, none may crash)
      static polibot::msgs::TerrainPatchDecoder patch_delta;
      std::vector<uint8_t> buf(8 + n);
      const int64_t h = polibot::terrain_patch_delta_t::getHash();
      for (int i = 0; i < 8; ++i)
        buf[i] = static_cast<uint8_t>(static_cast<uint64_t>(h) >> (56 - 8 * i));
      std::copy(d, d + n, buf.begin() + 8);
      if (hash)
        patch_delta.decode_delta(buf.data(), static_cast<int>(buf.size()));
      else
        patch_delta.decode_delta(d, static_cast<int>(n));
      break;
    }
    case 3:
      decode_as<polibot::clock_t>(d, n, hash);
      break;
    // suspension_state_t, planner_status_t, health_t and odometry_state_t carry strings: decoded
    // as the demo monitor decodes them (string layouts pre-checked, core/lcm_decode.hpp); the
    // monitor's whole input path is fuzz_demo_monitor.
    case 4:
      checked_as<polibot::suspension_state_t>(d, n, &polibot::core::status_detail_strings_ok);
      break;
    case 7:
      checked_as<polibot::planner_status_t>(d, n, &polibot::core::planner_status_strings_ok);
      break;
    case 10:
      checked_as<polibot::health_t>(d, n, &polibot::core::health_strings_ok);
      break;
    case 11:
      checked_as<polibot::odometry_state_t>(d, n, &polibot::core::status_detail_strings_ok);
      break;
    case 5:
      decode_as<polibot::sensor_summary_t>(d, n, hash);
      break;
    case 6:
      decode_as<polibot::drive_command_t>(d, n, hash);
      break;
    case 8:
      decode_as<polibot::path_t>(d, n, hash);
      break;
    case 9:
      decode_as<polibot::sim_ground_truth_t>(d, n, hash);
      break;
    default:
      break;
  }
  return 0;
}
