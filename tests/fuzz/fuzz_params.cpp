// YAML parameter files: the input as each process's parameter file (ParamReader checks, then the
// planner / proprio / suspension readers), as the world file and as a planner file read from disk
// (from_file: `base:` overlays, whose bases resolve beside the file, in the config and the share
// folders). Only ParamError / runtime_error may come out.
#include <stdexcept>

#include "fuzz_util.hpp"
#include "polibot/core/params.hpp"
#include "polibot/core/world.hpp"
#include "polibot/planner/planner_node.hpp"
#include "polibot/proprio/proprio_node.hpp"
#include "polibot/suspension/suspension_node.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const polibot::core::World world =
      polibot::core::load_world(polibot::core::default_world_path());
  if (size > 8192) return 0;  // yaml-cpp recurses per nesting level: keep inputs realistic
  const std::string text(reinterpret_cast<const char*>(data), size);
  for (int which = 0; which < 5; ++which) {
    try {
      auto r = polibot::core::ParamReader::from_string(text, "fuzz.yaml");
      if (which == 0) polibot::planner::read_planner_config(r, world);
      if (which == 1) polibot::proprio::read_proprio_params(r);
      if (which == 2) polibot::suspension::read_suspension_params(r, world);
      if (which == 3) {
        polibot::fuzz::MemFile f(data, size);
        if (f.ok()) polibot::core::load_world(f.path());
      }
      if (which == 4) {
        polibot::fuzz::MemFile f(data, size);
        if (!f.ok()) continue;
        auto from_disk = polibot::core::ParamReader::from_file(f.path());
        polibot::planner::read_planner_config(from_disk, world);
      }
    } catch (const std::runtime_error&) {
    }
  }
  return 0;
}
