// The LCM log reader polibot-replay uses (tools/replay/lcm_log_reader.hpp): bounded lengths,
// resynchronisation after damage, no crash, no unbounded allocation.
#include <stdexcept>

#include "lcm_log_reader.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    polibot::replay::LcmLogLimits lim;
    lim.max_data_bytes = 1 << 20;
    polibot::replay::LcmLogReader r(data, size, "fuzz", lim);
    polibot::replay::LcmLogRecord rec;
    int64_t n = 0;
    while (r.next(rec)) {
      if (rec.data.size() > static_cast<size_t>(lim.max_data_bytes) || rec.channel.empty())
        __builtin_trap();
      ++n;
    }
    if (n != r.events()) __builtin_trap();
  } catch (const std::runtime_error&) {
  }
  return 0;
}
