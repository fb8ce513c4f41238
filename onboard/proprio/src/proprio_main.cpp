// polibot-proprio: proprioceptive terrain classification on the rover's CAN stream.
//   polibot-proprio [--params FILE] [--lcm URL] [--can URL] [--clock system|sim] [--duration S]
#include <cstdio>

#include "polibot/core/node_runner.hpp"
#include "polibot/proprio/proprio_node.hpp"

int main(int argc, char** argv) {
  return polibot::core::run_node_main(
      argc, argv, "proprio", "proprio.yaml",
      [](polibot::core::ParamReader& params) -> std::unique_ptr<polibot::core::Node> {
        const polibot::proprio::ProprioConfig config =
            polibot::proprio::read_proprio_params(params);
        const std::optional<polibot::proprio::Model> model =
            polibot::proprio::load_configured_model(config);  // throws on a bad/incompatible model
        if (!model)
          std::fprintf(stderr,
                       "polibot-proprio: no model at '%s': windows are published as UNKNOWN "
                       "(no model); generate one with polibot-terrain train\n",
                       config.model_path.c_str());
        return std::make_unique<polibot::proprio::ProprioNode>(config, model);
      });
}
