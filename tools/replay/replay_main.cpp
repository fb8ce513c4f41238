// polibot-replay: deterministic lockstep replay of recorded logs through the onboard nodes.
//
//   polibot-replay [--candump FILE] [--lcm-log FILE] --nodes proprio,suspension,planner
//                  --out OUT.lcmlog [--out-candump OUT.log] [--params NAME=FILE]...
//                  [--world FILE] [--start S] [--duration S]
//
// The nodes are the same classes the live processes run (built from the same parameter files:
// by default <name>.yaml and world.yaml in the config folder, as the live processes).
#include <cstdio>
#include <cstring>
#include <functional>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "polibot/core/params.hpp"
#include "replay_engine.hpp"
#include "replay_registry.hpp"

int main(int argc, char** argv) {
  polibot::replay::ReplayInputs in;
  std::string nodes_arg, out, out_can, world;
  std::map<std::string, std::string> params;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "polibot-replay: %s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--candump")
      in.candump_path = next();
    else if (a == "--lcm-log")
      in.lcm_log_path = next();
    else if (a == "--nodes")
      nodes_arg = next();
    else if (a == "--out")
      out = next();
    else if (a == "--out-candump")
      out_can = next();
    else if (a == "--world")
      world = next();
    else if (a == "--start")
      in.start_offset_s = std::atof(next().c_str());
    else if (a == "--duration")
      in.duration_s = std::atof(next().c_str());
    else if (a == "--params") {
      const std::string kv = next();
      const auto eq = kv.find('=');
      if (eq == std::string::npos) {
        std::fprintf(stderr, "polibot-replay: --params wants NAME=FILE, got '%s'\n", kv.c_str());
        return 2;
      }
      params[kv.substr(0, eq)] = kv.substr(eq + 1);
    } else {
      std::fprintf(
          stderr,
          "usage: polibot-replay [--candump FILE] [--lcm-log FILE] --nodes a,b --out OUT.lcmlog\n"
          "                      [--out-candump FILE] [--params NAME=FILE] [--world FILE]\n"
          "                      [--start S] [--duration S]\n"
          "nodes available: %s\n",
          polibot::replay::available_nodes().c_str());
      return a == "--help" ? 0 : 2;
    }
  }
  if (nodes_arg.empty() || out.empty()) {
    std::fprintf(stderr, "polibot-replay: --nodes and --out are required (nodes available: %s)\n",
                 polibot::replay::available_nodes().c_str());
    return 2;
  }
  std::vector<std::unique_ptr<polibot::core::Node>> owned;
  std::vector<polibot::core::Node*> nodes;
  std::vector<std::string> produced;
  try {
    std::stringstream ss(nodes_arg);
    std::string name;
    while (std::getline(ss, name, ',')) {
      auto made = polibot::replay::make_node(name, params.count(name) ? params[name] : "", world);
      for (const auto& c : made.produced_channels) produced.push_back(c);
      nodes.push_back(made.node.get());
      owned.push_back(std::move(made.node));
    }
    const auto st = polibot::replay::run_replay(in, nodes, produced, out, out_can);
    std::printf(
        "polibot-replay: %lld CAN frames, %lld LCM events in (%lld recorded outputs dropped), "
        "%lld steps, %lld messages out, %lld CAN frames out, log time %.3f s\n",
        static_cast<long long>(st.can_frames), static_cast<long long>(st.lcm_events_in),
        static_cast<long long>(st.lcm_events_dropped), static_cast<long long>(st.steps),
        static_cast<long long>(st.messages_out), static_cast<long long>(st.can_frames_out),
        (st.last_time_us - st.first_time_us) * 1e-6);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "polibot-replay: %s\n", e.what());
    return 2;
  }
  return 0;
}
