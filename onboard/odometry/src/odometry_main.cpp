// polibot-odometry: slip-aware state estimation from the rover's own CAN sensors (encoders, IMU)
// plus optional absolute fixes (POLIBOT_POSE_FIX); publishes POLIBOT_POSE and POLIBOT_ODOMETRY.
//   polibot-odometry [--params FILE] [--lcm URL] [--can URL] [--clock system|sim] [--duration S]
#include "polibot/core/node_runner.hpp"
#include "polibot/odometry/odometry_node.hpp"

int main(int argc, char** argv) {
  return polibot::core::run_node_main(
      argc, argv, "odometry", "odometry.yaml",
      [](polibot::core::ParamReader& params) -> std::unique_ptr<polibot::core::Node> {
        return std::make_unique<polibot::odometry::OdometryNode>(
            polibot::odometry::read_odometry_params(params));
      });
}
