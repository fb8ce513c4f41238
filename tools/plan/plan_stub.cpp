#include <stdexcept>

#include "plan_commands.hpp"

namespace polibot::plan_tool {
int cmd_plan(const Args&) { throw std::runtime_error("plan: not built yet"); }
int cmd_bench(const Args&) { throw std::runtime_error("bench: not built yet"); }
}  // namespace polibot::plan_tool
