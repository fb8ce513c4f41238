// polibot-suspension: the analytical suspension model online (POLIBOT_POSE + POLIBOT_TERRAIN_PATCH
// -> POLIBOT_SUSPENSION at 20 Hz).
//   polibot-suspension [--params FILE] [--lcm URL] [--clock system|sim] [--duration S]
#include "polibot/core/node_runner.hpp"
#include "polibot/suspension/suspension_node.hpp"

int main(int argc, char** argv) {
  return polibot::core::run_node_main(
      argc, argv, "suspension", "suspension.yaml",
      polibot::core::WorldNodeFactory([](polibot::core::ParamReader& params,
                                         const polibot::core::World& world)
                                          -> std::unique_ptr<polibot::core::Node> {
        const polibot::suspension::SuspensionNodeConfig config =
            polibot::suspension::read_suspension_params(params, world);
        return std::make_unique<polibot::suspension::SuspensionNode>(config);
      }));
}
