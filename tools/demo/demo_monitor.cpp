// polibot-demo-monitor: watches a running stack over LCM, prints progress on the console (distance
// to goal, terrain felt vs the simulator's ground truth, replans), and when the planner reports
// GOAL_REACHED / NO_PATH (or the time limit passes) writes the summary (summary.json) and a report
// picture (report.png: map with material patches, planned and driven paths coloured by predicted
// terrain difficulty, KPI timelines). Exit code 0 when the goal was reached, 1 otherwise.
//
//   polibot-demo-monitor --dtm dtm.tif --materials materials.tif --out DIR [--timeout-sim S]
//                        [--timeout-wall S] [--lcm URL] [--lcm-log FILE] [--candump FILE]
// --candump: the run's candump log; the summary then has the motor energy (issue 19).
// --lcm-log: read a finished run's LCM log (e.g. polibot-closedloop's) instead of live LCM; the
// summary then has no wall-clock fields, so the same log gives the same bytes.
// Every message is checked before it is used (monitor.hpp); rejections are in summary.json.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <lcm/lcm-cpp.hpp>
#include <memory>
#include <string>

#include "monitor.hpp"
#include "polibot/msgs/channels.hpp"

namespace {

using polibot::demo::Monitor;

struct Options {
  std::string dtm_path, materials_path, out_dir = ".", url = "udpm://239.255.76.67:7667?ttl=0";
  std::string log_path, candump_path;
  double timeout_sim = 600, timeout_wall = 240;
};

// Returns false (after a message) on an unknown argument.
bool parse_args(int argc, char** argv, Options& o) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string { return i + 1 < argc ? argv[++i] : ""; };
    if (a == "--dtm")
      o.dtm_path = next();
    else if (a == "--materials")
      o.materials_path = next();
    else if (a == "--out")
      o.out_dir = next();
    else if (a == "--lcm")
      o.url = next();
    else if (a == "--lcm-log")
      o.log_path = next();
    else if (a == "--candump")
      o.candump_path = next();
    else if (a == "--timeout-sim")
      o.timeout_sim = std::atof(next().c_str());
    else if (a == "--timeout-wall")
      o.timeout_wall = std::atof(next().c_str());
    else {
      std::fprintf(stderr, "polibot-demo-monitor: unknown argument '%s'\n", a.c_str());
      return false;
    }
  }
  return true;
}

// Reads a whole LCM log; returns the end reason.
std::string read_log(const std::string& path, Monitor& mon, double timeout_sim) {
  lcm::LogFile log(path, "r");
  if (!log.good()) throw std::runtime_error("cannot read LCM log " + path);
  while (const lcm::LogEvent* ev = log.readNextEvent()) {
    mon.on_message(ev->channel, static_cast<const uint8_t*>(ev->data), ev->datalen);
    if (mon.sim_time_s() > timeout_sim) return "simulated-time limit";
  }
  return mon.finished() ? "planner finished" : "simulated-time limit";
}

// Live: until the planner finished (plus 1.5 s for the last health reports) or a time limit.
std::string watch_live(lcm::LCM& lcm, Monitor& mon, const Options& o, double& wall_s) {
  const auto start = std::chrono::steady_clock::now();
  auto wall = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };
  double next_print = 2.0, finished_at = -1;
  std::string end_reason;
  while (end_reason.empty()) {
    lcm.handleTimeout(100);
    const double w = wall();
    if (w >= next_print) {
      mon.print_progress(w);
      next_print += 2.0;
    }
    if (mon.finished() && finished_at < 0) finished_at = w;
    if (finished_at >= 0 && w - finished_at > 1.5)
      end_reason = "planner finished";
    else if (mon.sim_time_s() > o.timeout_sim)
      end_reason = "simulated-time limit";
    else if (w > o.timeout_wall)
      end_reason = "wall-time limit";
  }
  wall_s = wall();
  mon.print_progress(wall_s);
  return end_reason;
}

// Writes report.png (map when the DTM loads); exit code 0 when the goal was reached.
int write_picture(const Monitor& mon, const Options& o) {
  std::unique_ptr<polibot::maps::Dtm> dtm;
  if (!o.dtm_path.empty()) {
    try {
      dtm = std::make_unique<polibot::maps::Dtm>(polibot::maps::load_dtm(o.dtm_path));
      if (!o.materials_path.empty()) polibot::maps::load_material_map(*dtm, o.materials_path);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "polibot-demo-monitor: %s (report without map)\n", e.what());
      dtm.reset();
    }
  }
  mon.write_report(o.out_dir, dtm.get());
  std::printf("[demo] wrote %s/summary.json and %s/report.png\n", o.out_dir.c_str(),
              o.out_dir.c_str());
  return mon.reached() ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  if (!parse_args(argc, argv, o)) return 2;
  std::filesystem::create_directories(o.out_dir);
  auto mon = std::make_unique<Monitor>();
  if (!o.log_path.empty()) {
    try {
      const std::string end_reason = read_log(o.log_path, *mon, o.timeout_sim);
      if (!o.candump_path.empty()) mon->set_energy(polibot::demo::motor_energy(o.candump_path));
      mon->write_summary(o.out_dir, -1.0, end_reason);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "polibot-demo-monitor: %s\n", e.what());
      return 2;
    }
    return write_picture(*mon, o);
  }
  lcm::LCM lcm(o.url);
  if (!lcm.good()) {
    std::fprintf(stderr, "polibot-demo-monitor: cannot open LCM %s\n", o.url.c_str());
    return 2;
  }
  // Raw bytes through the LCM C API (docs/CONVENTIONS.md: the C++ wrapper trips UBSan); the
  // monitor decodes and checks them itself.
  for (const char* channel : polibot::demo::kMonitorChannels) {
    lcm_subscription_t* sub = lcm_subscribe(
        lcm.getUnderlyingLCM(), channel,
        [](const lcm_recv_buf_t* rb, const char* ch, void* self) {
          static_cast<Monitor*>(self)->on_message(ch, static_cast<const uint8_t*>(rb->data),
                                                  static_cast<int>(rb->data_size));
        },
        mon.get());
    lcm_subscription_set_queue_capacity(sub, polibot::msgs::subscriber_queue_capacity(channel));
  }
  double wall_s = 0;
  const std::string end_reason = watch_live(lcm, *mon, o, wall_s);
  if (!o.candump_path.empty()) mon->set_energy(polibot::demo::motor_energy(o.candump_path));
  mon->write_summary(o.out_dir, wall_s, end_reason);
  return write_picture(*mon, o);
}
