#pragma once
// The onboard nodes polibot-replay can run, built from their process parameter files.
#include <memory>
#include <string>
#include <vector>

#include "polibot/core/node.hpp"

namespace polibot::replay {

struct MadeNode {
  std::unique_ptr<core::Node> node;  // its channels: node->lcm_channels(), published_channels()
};

// params_path "" = <name>.yaml in the config folder, world_path "" = world.yaml there (as the
// live process would read them; polibot/core/resources.hpp). Throws for an unknown name or
// invalid parameters.
MadeNode make_node(const std::string& name, const std::string& params_path,
                   const std::string& world_path = "");
std::string available_nodes();

}  // namespace polibot::replay
