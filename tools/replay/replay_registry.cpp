#include "replay_registry.hpp"

#include <stdexcept>

#include "polibot/core/params.hpp"
#include "polibot/core/resources.hpp"
#include "polibot/core/world.hpp"
#include "polibot/msgs/channels.hpp"
#include "polibot/proprio/proprio_node.hpp"
#include "polibot/suspension/suspension_node.hpp"
#include "polibot/planner/planner_node.hpp"
#include "polibot/odometry/odometry_node.hpp"

namespace polibot::replay {

namespace {
// The node's params file: as given, else <name>.yaml in the config folder (resources.hpp).
std::string param_file(const std::string& given, const char* default_name) {
  return given.empty() ? core::find_config(default_name) : given;
}
// The world description: as given, else world.yaml in the config folder.
core::World world_of(const std::string& given) {
  return core::load_world(given.empty() ? core::default_world_path() : given);
}
}  // namespace

MadeNode make_node(const std::string& name, const std::string& params_path,
                   const std::string& world_path) {
  MadeNode m;
  if (name == "proprio") {
    auto cfg = proprio::load_proprio_params(param_file(params_path, "proprio.yaml"));
    auto model = proprio::load_configured_model(cfg);
    m.node = std::make_unique<proprio::ProprioNode>(cfg, model);
    return m;
  }
  if (name == "suspension") {
    auto r = core::ParamReader::from_file(param_file(params_path, "suspension.yaml"));
    auto cfg = suspension::read_suspension_params(r, world_of(world_path));
    m.node = std::make_unique<suspension::SuspensionNode>(cfg);
    return m;
  }
  if (name == "planner") {
    auto r = core::ParamReader::from_file(param_file(params_path, "planner.yaml"));
    auto cfg = planner::read_planner_config(r, world_of(world_path));
    // No monotonic clock: solve timings stay 0 so the replayed output is deterministic.
    m.node = std::make_unique<planner::PlannerNode>(cfg);
    return m;
  }
  if (name == "odometry") {
    m.node = std::make_unique<odometry::OdometryNode>(
        odometry::load_odometry_params(param_file(params_path, "odometry.yaml")));
    return m;
  }
  throw std::runtime_error("unknown node '" + name + "' (available: " + available_nodes() + ")");
}

std::string available_nodes() { return "proprio suspension planner odometry"; }

}  // namespace polibot::replay
