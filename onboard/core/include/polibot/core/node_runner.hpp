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
//   --max-clock-jump S  sim clock: reject POLIBOT_CLOCK jumps larger than S seconds (default 5)
// Health (POLIBOT_HEALTH, 1 Hz): the node's counters, then the runner's (LCM publish failures,
// clock backwards / jumps rejected / resyncs / undecodable clocks, the CAN transport's received,
// malformed, dropped and failed-send counts); state DEGRADED with the reason in `detail` when the
// node reports a problem (Node::health_problem), the clock was rejected, steps allocate or overrun.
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
  // Sim clock: a POLIBOT_CLOCK more than this ahead of the current time (or behind it) is rejected
  // and counted (clock_jumps_rejected / clock_backwards); 10 consistent rejected clocks in a row
  // are taken as a new time base (a restarted simulator: clock_resyncs).
  double max_clock_jump_s = 5.0;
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
