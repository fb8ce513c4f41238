// polibot-demo-monitor's input path (issue 16): a sequence of LCM messages on the channels the
// monitor reads, each decoded, checked and applied by Monitor::on_message (monitor.hpp), then the
// summary. Input: records of [channel selector u8][hash? u8][length u16][bytes]; with the hash flag
// the type's fingerprint is prefixed so the fuzzer explores the fields. The summary must stay
// printable text (strings from the bus escaped, no raw control characters).
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "fuzz_util.hpp"
#include "monitor.hpp"

namespace {
int64_t hash_of(int channel) {
  using namespace polibot;
  switch (channel) {
    case 0:
      return sim_ground_truth_t::getHash();
    case 1:
      return pose_t::getHash();
    case 2:
      return odometry_state_t::getHash();
    case 3:
      return terrain_class_t::getHash();
    case 4:
      return suspension_state_t::getHash();
    case 5:
      return planner_status_t::getHash();
    case 6:
      return path_t::getHash();
    default:
      return health_t::getHash();
  }
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size > 300000) return 0;
  auto mon = std::make_unique<polibot::demo::Monitor>();
  polibot::fuzz::Bytes in(data, size);
  std::vector<uint8_t> buf;
  while (!in.empty()) {
    const int channel = in.u8() % 8;
    const bool with_hash = in.u8() & 1;
    const size_t len = std::min<size_t>(in.get<uint16_t>(), in.left());
    buf.clear();
    if (with_hash) {
      const int64_t h = hash_of(channel);
      for (int i = 0; i < 8; ++i)
        buf.push_back(static_cast<uint8_t>(static_cast<uint64_t>(h) >> (56 - 8 * i)));
    }
    for (size_t i = 0; i < len; ++i) buf.push_back(in.u8());
    mon->on_message(polibot::demo::kMonitorChannels[channel], buf.data(),
                    static_cast<int>(buf.size()));
  }
  const std::string s = mon->summary_json(-1, "fuzz");
  for (unsigned char c : s)
    if (c != '\n' && (c < 0x20 || c > 0x7E)) std::abort();
  return 0;
}
