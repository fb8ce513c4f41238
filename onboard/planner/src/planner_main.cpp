// polibot-planner: the onboard planning process (see planner_node.hpp).
#include "polibot/core/clock.hpp"
#include "polibot/core/node_runner.hpp"
#include "polibot/planner/planner_node.hpp"

int main(int argc, char** argv) {
  return polibot::core::run_node_main(
      argc, argv, "planner", "planner.yaml",
      polibot::core::WorldNodeFactory([](polibot::core::ParamReader& params,
                                         const polibot::core::World& world)
                                          -> std::unique_ptr<polibot::core::Node> {
        const auto cfg = polibot::planner::read_planner_config(params, world);
        return std::make_unique<polibot::planner::PlannerNode>(
            cfg, [] { return polibot::core::SystemClock::monotonic_us(); });
      }));
}
