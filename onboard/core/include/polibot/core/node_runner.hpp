#pragma once
// Runs a Node as a live process: LCM over UDP multicast, a CAN transport, the system clock or the
// simulation clock (POLIBOT_CLOCK), a periodic loop with overrun/latency statistics published on
// POLIBOT_HEALTH at 1 Hz, clean stop on SIGINT/SIGTERM.
//
// Command line of every process built with run_node_main:
//   --params FILE     YAML parameter file (default: <name>.yaml in the config folder, see
//                     resources.hpp: build/etc/polibot, PREFIX/etc/polibot, /etc/polibot)
//   --world FILE      the stack's world description (default: world.yaml in the config folder);
//                     read only by processes built with a WorldNodeFactory, accepted by all
//   --lcm URL         LCM provider (default udpm://239.255.76.67:7667?ttl=0)
//   --can URL         CAN transport (default udpbus:239.255.76.68:7668; socketcan:vcan0 on a rover)
//   --clock MODE      system | sim (advance on POLIBOT_CLOCK from polibot-sim)
//   --duration S      stop after S seconds of node-clock time (0 = run until signalled)
//   --rt-priority P   request SCHED_FIFO priority P (warning if not permitted); --no-mlock
#include <functional>
#include <memory>
#include <string>

#include "polibot/core/node.hpp"
#include "polibot/core/params.hpp"
#include "polibot/core/world.hpp"

namespace polibot::core {

struct NodeRunnerOptions {
  std::string params_path;
  std::string lcm_url = "udpm://239.255.76.67:7667?ttl=0";
  std::string can_url = "udpbus:239.255.76.68:7668";
  bool sim_clock = false;
  double duration_s = 0.0;
  int fifo_priority = 0;
  bool lock_memory = true;
};

using NodeFactory = std::function<std::unique_ptr<Node>(ParamReader& params)>;
// For processes that need the world description (gravity, soils, geometry, vehicle).
using WorldNodeFactory =
    std::function<std::unique_ptr<Node>(ParamReader& params, const World& world)>;

// Parses the command line (see above), reads and validates the parameters through the factory
// (which must call params.finish()), runs the node. Returns the process exit code; parameter and
// setup errors print a clear message and return 2.
// default_params: a bare file name ("planner.yaml") is found in the config folder at start.
int run_node_main(int argc, char** argv, const char* process_name,
                  const std::string& default_params, const NodeFactory& factory);
int run_node_main(int argc, char** argv, const char* process_name,
                  const std::string& default_params, const WorldNodeFactory& factory);

// Runs an already-constructed node with explicit options (used by run_node_main and by tests).
int run_node(Node& node, const NodeRunnerOptions& options);

}  // namespace polibot::core
