#include "replay_registry.hpp"

#include <stdexcept>

#include "polibot/core/params.hpp"
#ifdef POLIBOT_HAVE_PROPRIO
#include "polibot/proprio/proprio_node.hpp"
#endif
#ifdef POLIBOT_HAVE_SUSPENSION
#include "polibot/suspension/suspension_node.hpp"
#endif
#ifdef POLIBOT_HAVE_PLANNER
#include "polibot/planner/planner_node.hpp"
#endif

namespace polibot::replay {

namespace {
std::string param_file(const std::string& given, const char* default_rel) {
  return given.empty() ? std::string(POLIBOT_SOURCE_DIR) + "/" + default_rel : given;
}
}  // namespace

MadeNode make_node(const std::string& name, const std::string& params_path) {
  MadeNode m;
#ifdef POLIBOT_HAVE_PROPRIO
  if (name == "proprio") {
    auto cfg = proprio::load_proprio_params(
        param_file(params_path, "onboard/proprio/params/proprio.yaml"));
    auto model = proprio::load_configured_model(cfg);
    m.node = std::make_unique<proprio::ProprioNode>(cfg, model);
    m.produced_channels = {"POLIBOT_TERRAIN", "POLIBOT_SENSORS"};
    return m;
  }
#endif
#ifdef POLIBOT_HAVE_SUSPENSION
  if (name == "suspension") {
    auto r = core::ParamReader::from_file(
        param_file(params_path, "onboard/suspension/params/suspension.yaml"));
    auto cfg = suspension::read_suspension_params(r);
    m.node = std::make_unique<suspension::SuspensionNode>(cfg);
    m.produced_channels = {"POLIBOT_SUSPENSION"};
    return m;
  }
#endif
#ifdef POLIBOT_HAVE_PLANNER
  if (name == "planner") {
    auto r = core::ParamReader::from_file(
        param_file(params_path, "onboard/planner/params/planner.yaml"));
    auto cfg = planner::read_planner_config(r);
    // No monotonic clock: solve timings stay 0 so the replayed output is deterministic.
    m.node = std::make_unique<planner::PlannerNode>(cfg);
    m.produced_channels = {"POLIBOT_PLANNER_STATUS", "POLIBOT_PATH_GLOBAL", "POLIBOT_PATH_LOCAL",
                           "POLIBOT_DRIVE_COMMAND"};
    return m;
  }
#endif
  throw std::runtime_error("unknown node '" + name + "' (available: " + available_nodes() + ")");
}

std::string available_nodes() {
  std::string s;
#ifdef POLIBOT_HAVE_PROPRIO
  s += "proprio ";
#endif
#ifdef POLIBOT_HAVE_SUSPENSION
  s += "suspension ";
#endif
#ifdef POLIBOT_HAVE_PLANNER
  s += "planner ";
#endif
  return s;
}

}  // namespace polibot::replay
