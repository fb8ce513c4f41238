// candump -L reader: the input as one line for parse_candump_line, and as a whole log file
// through the "candump:" transport (line splitting, NUL bytes, over-long lines).
#include <string>

#include "fuzz_util.hpp"
#include "polibot/can_bus/can_transport.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string line(reinterpret_cast<const char*>(data), size);
  polibot::can::CanFrame f;
  char iface[16];
  polibot::can_bus::parse_candump_line(line.c_str(), f, iface, sizeof iface);
  polibot::fuzz::MemFile file(data, size);
  if (!file.ok()) return 0;
  auto t = polibot::can_bus::open_can_transport("candump:" + file.path());
  polibot::can::CanFrame frames[16];
  uint64_t got = 0;
  int n;
  while ((n = t->receive(frames, 16, 0)) >= 0) got += static_cast<uint64_t>(n);
  if (got != t->stats().rx) __builtin_trap();  // every frame returned is counted
  return 0;
}
