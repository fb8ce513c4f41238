// polibot-replay: deterministic lockstep replay of recorded logs through the onboard nodes.
//
//   polibot-replay [--candump FILE] [--lcm-log FILE] --nodes proprio,suspension,planner
//                  --out OUT.lcmlog [--out-candump OUT.log] [--params NAME=FILE]...
//                  [--world FILE] [--start S] [--duration S]
//
// The nodes are the same classes the live processes run (built from the same parameter files:
// by default <name>.yaml and world.yaml in the config folder, as the live processes).
#include <cmath>
#include <cstdio>
#include <cstdlib>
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
    else if (a == "--start" || a == "--duration" || a == "--max-time-jump") {
      const std::string text = next();
      char* end = nullptr;
      const double v = std::strtod(text.c_str(), &end);
      const double lo = a == "--max-time-jump" ? 1e-3 : 0.0;
      if (text.empty() || *end != '\0' || !std::isfinite(v) || v < lo || v > 1e9) {
        std::fprintf(stderr, "polibot-replay: %s wants a number in [%g, 1e9] s, got '%s'\n",
                     a.c_str(), lo, text.c_str());
        return 2;
      }
      (a == "--start"      ? in.start_offset_s
       : a == "--duration" ? in.duration_s
                           : in.max_time_jump_s) = v;
    } else if (a == "--params") {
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
          "                      [--start S] [--duration S] [--max-time-jump S]\n"
          "exit status: 0 ok, 2 usage or unreadable input, 3 replayed but the input was damaged,\n"
          "             4 a node published on a channel it does not declare (a bug)\n"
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
  try {
    std::stringstream ss(nodes_arg);
    std::string name;
    while (std::getline(ss, name, ',')) {
      auto made = polibot::replay::make_node(name, params.count(name) ? params[name] : "", world);
      nodes.push_back(made.node.get());
      owned.push_back(std::move(made.node));
    }
    const auto st = polibot::replay::run_replay(in, nodes, out, out_can);
    std::printf(
        "polibot-replay: %lld CAN frames, %lld LCM events in (%lld recorded outputs dropped), "
        "%lld steps, %lld messages out, %lld CAN frames out, log time %.3f s\n",
        static_cast<long long>(st.can_frames), static_cast<long long>(st.lcm_events_in),
        static_cast<long long>(st.lcm_events_dropped), static_cast<long long>(st.steps),
        static_cast<long long>(st.messages_out), static_cast<long long>(st.can_frames_out),
        (static_cast<double>(st.last_time_us) - static_cast<double>(st.first_time_us) -
         static_cast<double>(st.skipped_time_us)) *
            1e-6);
    if (st.time_jumps_rejected || st.time_gaps_skipped)
      std::printf(
          "polibot-replay: %lld events with a time jump dropped, %lld gaps (%.3f s) not "
          "stepped through\n",
          static_cast<long long>(st.time_jumps_rejected),
          static_cast<long long>(st.time_gaps_skipped), st.skipped_time_us * 1e-6);
    if (st.input_damaged()) {
      const auto& d = st.lcm_damage;
      std::fprintf(stderr,
                   "polibot-replay: input damaged: %lld malformed candump lines; LCM log: %lld "
                   "damaged regions (%lld bytes skipped), %lld bad event headers%s\n",
                   static_cast<long long>(st.candump_malformed_lines),
                   static_cast<long long>(d.damaged_regions),
                   static_cast<long long>(d.bytes_skipped), static_cast<long long>(d.bad_headers),
                   d.truncated_tail ? ", truncated last event" : "");
      return 3;
    }
    if (st.undeclared_messages > 0) {
      std::fprintf(stderr,
                   "polibot-replay: %lld messages on channels their node does not declare in "
                   "published_channels() (first: %s)\n",
                   static_cast<long long>(st.undeclared_messages), st.undeclared_example.c_str());
      return 4;
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "polibot-replay: %s\n", e.what());
    return 2;
  }
  return 0;
}
