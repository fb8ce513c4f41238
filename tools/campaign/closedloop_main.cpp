// polibot-closedloop: one deterministic closed-loop run in one process, on the simulation clock.
//
//   polibot-closedloop --scenario FILE --out DIR [--sim-params FILE] [--proprio-params FILE]
//                      [--suspension-params FILE] [--planner-params FILE] [--world FILE]
//                      (--planner-params default: the scenario's planner_params, else the
//                      planner.yaml of the config folder)
//                      [--timeout-sim S]
//                      [--after-finish S] [--candump 0|1] [--log all|monitor]
//                      [--localization sim|odometry] [--odometry-params FILE]
//                      [--pose-fix-rate HZ] [--pose-fix-noise M] [--pose-fix-yaw-noise RAD]
//                      [--pose-fix-until S] [--patch-keyframe-s S]
//
// The simulator (polibot::sim::Simulation) and the onboard Node objects (proprio, suspension,
// planner, and with --localization odometry the estimator — the same classes the polibot-<process>
// executables run, built by polibot_replay's make_node) are stepped in one thread in lockstep:
// after each 1 ms physics step every node whose period boundary has passed is stepped, in a fixed
// order. The simulator's CAN frames and LCM messages reach the nodes before their next step (as on
// one host); a node's LCM output reaches the other nodes at once (as in polibot-replay); its CAN
// output (MOTOR_CMD) reaches the simulator before the next physics step. No sockets, no threads, no
// wall clock in the loop, so the same files + seeds give byte-identical outputs.
//
// Outputs in DIR: polibot.lcmlog (every message on its sim time; the demo monitor turns it into
// summary.json with --lcm-log; `--log monitor` keeps only the channels the monitor reads, a
// tenth of the size), can.log (candump, optional) and timing.json (wall seconds, CPU seconds
// at init and per component in the loop — machine-dependent, so kept out of the deterministic
// outputs).
// The run stops --after-finish S of sim time after the planner reports GOAL_REACHED or NO_PATH,
// or at --timeout-sim. --localization odometry is the rover stack: the simulator publishes no
// POLIBOT_POSE, polibot-odometry's node does, from the CAN frames and the simulator's absolute
// fixes (--pose-fix-*, the simulator's PoseOutput; default none: an estimator that starts on a
// fix then needs --pose-fix-rate, and --pose-fix-yaw-noise unless odometry.yaml takes the yaw
// from its params; checked before the run, exit 2). --patch-keyframe-s overrides the
// simulator's patch_keyframe_s (0: full terrain patches only, no POLIBOT_TERRAIN_PATCH_DELTA).
// Exit code 0 when the run completed (whatever its outcome), 2 on bad input.
#include <time.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <polibot/planner_status_t.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "polibot/can_bus/can_transport.hpp"
#include "polibot/core/lcm_sinks.hpp"
#include "polibot/core/resources.hpp"
#include "polibot/msgs/channels.hpp"
#include "polibot/odometry/odometry_node.hpp"
#include "polibot/sim/simulation.hpp"
#include "replay_registry.hpp"

namespace {

double thread_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}
double wall_s() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

struct Options {
  std::string scenario, out_dir, sim_params = polibot::sim::default_params_path();
  std::string params[3];  // proprio, suspension, planner ("" = the process's default file)
  std::string world;      // "" = world.yaml of the config folder, as the live processes
  double timeout_sim_s = 900.0;
  double after_finish_s = 1.5;
  bool candump = false;
  bool log_all = true;
  bool odometry = false;           // --localization odometry
  std::string odometry_params;     // "" = odometry.yaml of the config folder
  polibot::sim::PoseOutput pose;   // the simulator's localisation output
  double patch_keyframe_s = -1.0;  // < 0: the sim params file's
};

// What polibot-demo-monitor reads (--log monitor): the terrain patches and the high-rate sensor
// channels are most of a full log.
const char* kMonitorChannels[] = {polibot::msgs::kSimTruth,   polibot::msgs::kTerrain,
                                  polibot::msgs::kSuspension, polibot::msgs::kPlannerStatus,
                                  polibot::msgs::kPathGlobal, polibot::msgs::kHealth};
bool monitor_channel(const char* channel) {
  for (const char* c : kMonitorChannels)
    if (std::strcmp(c, channel) == 0) return true;
  return false;
}

constexpr int kMaxNodes = 4;
const char* kNodeNames[kMaxNodes] = {"proprio", "suspension", "planner", "odometry"};

// Routes every message to the LCM log and to the nodes subscribed to it (except its sender).
// Watches the planner status for the end of the run.
class Router final : public polibot::core::MessageSink {
 public:
  Router(polibot::core::LcmLogSink& log, std::vector<polibot::core::Node*>& nodes,
         std::vector<std::vector<std::string>>& subs, bool log_all)
      : log_(log), nodes_(nodes), subs_(subs), log_all_(log_all) {}
  void publish_raw(const char* channel, const uint8_t* data, int size, int64_t utime) override {
    // The simulator's health message carries process timings only the live process fills in;
    // here they would be zeros, so it is left out.
    if (sender_ < 0 && std::strcmp(channel, polibot::msgs::kHealth) == 0) return;
    if (log_all_ || monitor_channel(channel)) log_.publish_raw(channel, data, size, utime);
    if (std::strcmp(channel, polibot::msgs::kPlannerStatus) == 0) {
      polibot::planner_status_t st;
      if (st.decode(data, 0, size) > 0 &&
          (st.state == polibot::planner_status_t::STATE_GOAL_REACHED ||
           st.state == polibot::planner_status_t::STATE_NO_PATH) &&
          finished_at_us < 0)
        finished_at_us = utime;
    }
    for (size_t i = 0; i < nodes_.size(); ++i) {
      if (static_cast<int>(i) == sender_) continue;
      for (const auto& c : subs_[i])
        if (c == channel) {
          const double c0 = thread_cpu_s();
          nodes_[i]->on_lcm(channel, data, size, utime);
          cpu_s[i] += thread_cpu_s() - c0;
          break;
        }
    }
  }
  int sender_ = -1;  // -1 = simulator
  int64_t finished_at_us = -1;
  double cpu_s[kMaxNodes] = {0, 0, 0, 0};

 private:
  polibot::core::LcmLogSink& log_;
  std::vector<polibot::core::Node*>& nodes_;
  std::vector<std::vector<std::string>>& subs_;
  bool log_all_;
};

// Simulator frames: to the nodes that read CAN, and to the candump log.
class SimCanSink final : public polibot::core::CanSink {
 public:
  SimCanSink(std::vector<polibot::core::Node*>& nodes, polibot::can_bus::CandumpLogWriter* log,
             double* cpu)
      : nodes_(nodes), log_(log), cpu_(cpu) {}
  bool send(const polibot::can::CanFrame& f) override {
    if (log_) log_->write(f);
    for (size_t i = 0; i < nodes_.size(); ++i)
      if (nodes_[i]->wants_can()) {
        const double c0 = thread_cpu_s();
        nodes_[i]->on_can(f);
        cpu_[i] += thread_cpu_s() - c0;
      }
    return true;
  }

 private:
  std::vector<polibot::core::Node*>& nodes_;
  polibot::can_bus::CandumpLogWriter* log_;
  double* cpu_;
};

// Node frames (MOTOR_CMD): to the simulator (applied from its next step) and the candump log.
class NodeCanSink final : public polibot::core::CanSink {
 public:
  NodeCanSink(polibot::sim::Simulation& sim, polibot::can_bus::CandumpLogWriter* log)
      : sim_(sim), log_(log) {}
  bool send(const polibot::can::CanFrame& frame) override {
    polibot::can::CanFrame f = frame;
    f.timestamp_us = sim_.now_us();
    if (log_) log_->write(f);
    sim_.receive_can(f);
    return true;
  }

 private:
  polibot::sim::Simulation& sim_;
  polibot::can_bus::CandumpLogWriter* log_;
};

int usage() {
  std::fprintf(
      stderr,
      "usage: polibot-closedloop --scenario FILE --out DIR [--sim-params FILE]\n"
      "         [--proprio-params FILE] [--suspension-params FILE] [--planner-params FILE]\n"
      "         [--world FILE] [--timeout-sim S] [--after-finish S] [--candump 0|1] [--log "
      "all|monitor]\n"
      "         [--localization sim|odometry] [--odometry-params FILE] [--pose-fix-rate HZ]\n"
      "         [--pose-fix-noise M] [--pose-fix-yaw-noise RAD] [--pose-fix-until S]\n"
      "         [--patch-keyframe-s S]\n");
  return 2;
}

bool parse(int argc, char** argv, Options& o) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (i + 1 >= argc) return false;
    const std::string v = argv[++i];
    if (a == "--scenario")
      o.scenario = v;
    else if (a == "--out")
      o.out_dir = v;
    else if (a == "--sim-params")
      o.sim_params = v;
    else if (a == "--proprio-params")
      o.params[0] = v;
    else if (a == "--suspension-params")
      o.params[1] = v;
    else if (a == "--planner-params")
      o.params[2] = v;
    else if (a == "--world")
      o.world = v;
    else if (a == "--timeout-sim")
      o.timeout_sim_s = std::stod(v);
    else if (a == "--after-finish")
      o.after_finish_s = std::stod(v);
    else if (a == "--candump")
      o.candump = v == "1";
    else if (a == "--log" && (v == "all" || v == "monitor"))
      o.log_all = v == "all";
    else if (a == "--localization" && (v == "sim" || v == "odometry"))
      o.odometry = v == "odometry";
    else if (a == "--odometry-params")
      o.odometry_params = v;
    else if (a == "--pose-fix-rate")
      o.pose.fix_rate_hz = std::stod(v);
    else if (a == "--pose-fix-noise")
      o.pose.fix_noise_m = std::stod(v);
    else if (a == "--pose-fix-yaw-noise")
      o.pose.fix_yaw_noise_rad = std::stod(v);
    else if (a == "--pose-fix-until")
      o.pose.fix_until_s = std::stod(v);
    else if (a == "--patch-keyframe-s")
      o.patch_keyframe_s = std::stod(v);
    else
      return false;
  }
  o.pose.publish_pose = !o.odometry;
  const bool fix_ok = std::isfinite(o.pose.fix_rate_hz) && o.pose.fix_rate_hz >= 0 &&
                      o.pose.fix_rate_hz <= 1000 && std::isfinite(o.pose.fix_noise_m) &&
                      o.pose.fix_noise_m >= 0 && std::isfinite(o.pose.fix_yaw_noise_rad) &&
                      o.pose.fix_yaw_noise_rad >= 0 && std::isfinite(o.pose.fix_until_s);
  return !o.scenario.empty() && !o.out_dir.empty() && o.timeout_sim_s > 0 &&
         !(o.patch_keyframe_s > 3600) && o.after_finish_s >= 0 && fix_ok;
}

void write_timing(const Options& o, double wall, double init_cpu, double sim_cpu,
                  const double* node_cpu, int n_nodes, int64_t sim_us, const char* end) {
  std::ofstream f(o.out_dir + "/timing.json");
  f << "{\n  \"engine\": \"lockstep\",\n  \"end\": \"" << end
    << "\",\n  \"sim_time_s\": " << sim_us * 1e-6 << ",\n  \"wall_time_s\": " << wall
    << ",\n  \"init_cpu_s\": " << init_cpu << ",\n  \"cpu_s\": {\"sim\": " << sim_cpu;
  for (int i = 0; i < n_nodes; ++i) f << ", \"" << kNodeNames[i] << "\": " << node_cpu[i];
  f << "}\n}\n";
  if (!f) throw std::runtime_error("cannot write " + o.out_dir + "/timing.json");
}

}  // namespace

// --localization odometry: an estimator that starts on the simulator's fixes must get one it can
// start from, or it publishes no pose and the planner never drives (the run would only time
// out). Checked before anything runs: no fixes at all, or fixes without yaw while the params
// wait for a fix with yaw (initial_pose.yaw_when_fix_has_none: wait), is a usage error.
// Precondition: o.odometry_params resolved (not "").
void check_odometry_can_start(const Options& o) {
  if (!o.odometry) return;
  const std::string& path = o.odometry_params;
  const polibot::odometry::OdometryConfig c = polibot::odometry::load_odometry_params(path);
  if (!c.initial_pose_from_fix) return;  // starts from its params
  if (!(o.pose.fix_rate_hz > 0))
    throw std::runtime_error("--localization odometry: " + path +
                             " starts on the first pose fix (initial_pose.source: fix), but "
                             "there are none: give --pose-fix-rate HZ (and --pose-fix-until S)");
  if (!(o.pose.fix_yaw_noise_rad > 0) && !c.initial_yaw_from_params)
    throw std::runtime_error("--localization odometry: the fixes carry no yaw and " + path +
                             " waits for one with yaw (initial_pose.yaw_when_fix_has_none: "
                             "wait): give --pose-fix-yaw-noise RAD (> 0) or set it to params");
}

int main(int argc, char** argv) try {
  Options o;
  if (!parse(argc, argv, o)) return usage();
  // The file the odometry node reads (make_node below), resolved once: "" = the config folder's.
  if (o.odometry && o.odometry_params.empty())
    o.odometry_params = polibot::core::find_config("odometry.yaml");
  check_odometry_can_start(o);
  std::filesystem::create_directories(o.out_dir);
  const double wall0 = wall_s(), init0 = thread_cpu_s();
  polibot::sim::Scenario sc = polibot::sim::load_scenario(o.scenario, o.world);
  // A scenario that brings its site (planner_params: its prior map and goal) runs with them
  // unless --planner-params says otherwise; neither: the planner's default file.
  if (o.params[2].empty()) o.params[2] = sc.planner_params_path;
  // The run ends on the planner's verdict or the time limit, never on the scenario's duration.
  sc.duration_s = o.timeout_sim_s;
  polibot::sim::SimParams sp = polibot::sim::load_sim_params(o.sim_params);
  if (o.patch_keyframe_s >= 0) sp.patch_keyframe_s = o.patch_keyframe_s;
  polibot::sim::Simulation sim(sc, sp);
  sim.set_pose_output(o.pose);

  std::vector<polibot::replay::MadeNode> made;
  std::vector<polibot::core::Node*> nodes;
  std::vector<std::vector<std::string>> subs;
  const int n_nodes = o.odometry ? 4 : 3;
  for (int i = 0; i < n_nodes; ++i) {
    const std::string& params = i < 3 ? o.params[i] : o.odometry_params;
    made.push_back(polibot::replay::make_node(kNodeNames[i], params, o.world));
    nodes.push_back(made.back().node.get());
    subs.push_back(nodes.back()->lcm_channels());
  }
  polibot::core::LcmLogSink log(o.out_dir + "/polibot.lcmlog");
  std::unique_ptr<polibot::can_bus::CandumpLogWriter> candump;
  if (o.candump)
    candump = std::make_unique<polibot::can_bus::CandumpLogWriter>(o.out_dir + "/can.log", "vcan0");
  Router router(log, nodes, subs, o.log_all);
  SimCanSink sim_can(nodes, candump.get(), router.cpu_s);
  NodeCanSink node_can(sim, candump.get());
  polibot::core::NodeOutputs outputs{router, node_can};

  const double init_cpu = thread_cpu_s() - init0;  // maps, models, planner set-up
  std::vector<int64_t> next_step(nodes.size(), 0);
  double sim_cpu = 0.0;
  const char* end = "simulated-time limit";
  while (!sim.done()) {
    router.sender_ = -1;
    const double c0 = thread_cpu_s();
    sim.step(&sim_can, &router);
    sim_cpu += thread_cpu_s() - c0;
    const int64_t now = sim.now_us();
    // Every boundary <= now, boundaries in increasing order across nodes, ties in node order.
    while (true) {
      int best = -1;
      for (size_t i = 0; i < nodes.size(); ++i)
        if (next_step[i] <= now && (best < 0 || next_step[i] < next_step[best]))
          best = static_cast<int>(i);
      if (best < 0) break;
      router.sender_ = best;
      const double n0 = thread_cpu_s();
      nodes[best]->step(next_step[best], outputs);
      router.cpu_s[best] += thread_cpu_s() - n0;
      next_step[best] += nodes[best]->period_us();
    }
    if (router.finished_at_us >= 0 &&
        now - router.finished_at_us >= static_cast<int64_t>(o.after_finish_s * 1e6)) {
      end = "planner finished";
      break;
    }
  }
  if (candump) candump->flush();
  write_timing(o, wall_s() - wall0, init_cpu, sim_cpu, router.cpu_s, n_nodes, sim.now_us(), end);
  std::fprintf(stderr, "polibot-closedloop: %s after %.1f s simulated, %.1f s wall\n", end,
               sim.now_us() * 1e-6, wall_s() - wall0);
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "polibot-closedloop: %s\n", e.what());
  return 2;
}
