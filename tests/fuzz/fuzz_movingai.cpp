// MovingAI .map and .scen loaders: the input as either file.
#include <stdexcept>

#include "fuzz_util.hpp"
#include "polibot/maps/movingai.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  polibot::fuzz::MemFile f(data, size);
  if (!f.ok()) return 0;
  try {
    const auto m = polibot::maps::load_movingai_map(f.path());
    if (m.blocked.size() != static_cast<size_t>(m.width) * m.height) __builtin_trap();
    polibot::maps::to_planner_grid(m);
  } catch (const std::runtime_error&) {
  }
  try {
    polibot::maps::load_movingai_scen(f.path());
  } catch (const std::runtime_error&) {
  }
  return 0;
}
