// polibot-sim: the Polibot simulator process.
//
//   polibot-sim --scenario FILE|NAME [--params FILE] [--world FILE] [--can URL|none] [--lcm
//   URL|none]
//               [--mode realtime|lockstep] [--duration S] [--speed-factor X]
//               [--candump FILE] [--lcm-log FILE]
//               [--no-pose] [--pose-fix-rate HZ] [--pose-fix-noise M] [--pose-fix-yaw-noise RAD]
//               [--pose-fix-until S] [--truth-rate HZ]   (see polibot::sim::PoseOutput)
//               [--silence-can NODE:FROM_S:DURATION_S]   (fault injection: no frames of NODE =
//               motor_left|motor_right|imu|loadcell on the bus in that window of sim time)
//               [--patch-keyframe-s S]   (a full terrain patch every S s, deltas in between;
//               0 = full patches only; default: patch_keyframe_s of the params file)
//               [--patch-rows-per-step N]   (terrain patch rows sampled per step; default 4 in
//               realtime, spreading the 2 Hz patch over 40 steps; 0 and lockstep: in one step)
//               [--output-queue-kib K]   (realtime: frames and messages leave through a K KiB ring
//               drained by an I/O thread, default 8192; 0: sent inside the step)
//               [--rt-priority P]   (SCHED_FIFO priority P of the stepping thread; a warning and
//               the default scheduler where it is not permitted)
//   polibot-sim validate --json FILE [--reduced] [--scenario-dir DIR] [--params FILE]
//                        [--png-dir DIR | --no-png]   (default: PNGs next to the JSON)
//                        [--physics-dt S]   (every scenario at this physics step, s)
//                        [--only NAME[,NAME...]]   (these scenarios only: static, bump, ...)
//   polibot-sim --scenario FILE|NAME --print-planner-params | --print-terrain-files
//               (no run: the scenario's planner_params, absolute, or an empty line; the dtm
//               terrain's dtm_file and material_file, one line each, for bash tools; exit 0)
//
// realtime: paced to the wall clock (x speed-factor); lockstep: as fast as possible, deterministic
// when the commands come from the scenario's scripted profile (same scenario + seed -> the same
// bytes in the candump log). CAN frames leave through a CanTransport (default the user-space bus
// udpbus:239.255.76.68:7668), MOTOR_CMD frames arrive through it.
#include <sys/resource.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <lcm/lcm-cpp.hpp>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>

#include "polibot/can_bus/can_transport.hpp"
#include "polibot/core/lcm_sinks.hpp"
#include "polibot/core/output_queue.hpp"
#include "polibot/core/realtime.hpp"
#include "polibot/core/resources.hpp"
#include "polibot/core/timing_stats.hpp"
#include "polibot/msgs/terrain_patch_view.hpp"
#include "polibot/sim/simulation.hpp"
#include "polibot/sim/validation.hpp"

namespace {

using polibot::can::CanFrame;

// SIGINT/SIGTERM end the loop after the current tick, so the candump and LCM logs are flushed and
// closed on a whole record (a stop of the stack used to cut their last 4 KiB).
std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop.store(true); }

// Strict number: the whole argument, finite.
double number_arg(const std::string& flag, const std::string& text) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || !std::isfinite(v))
    throw std::runtime_error(flag + " wants a number, got '" + text + "'");
  return v;
}

struct BusSink final : polibot::core::CanSink {
  polibot::can_bus::CanTransport* transport = nullptr;
  polibot::can_bus::CandumpLogWriter* log = nullptr;
  uint64_t failures = 0;
  bool send(const CanFrame& f) override {
    bool ok = true;
    if (transport && !transport->send(f)) ok = false;
    if (log && !log->write(f)) ok = false;
    if (!ok) ++failures;
    return ok;
  }
};

struct TeeSink final : polibot::core::MessageSink {
  polibot::core::MessageSink* a = nullptr;
  polibot::core::MessageSink* b = nullptr;
  void publish_raw(const char* channel, const uint8_t* data, int size, int64_t utime) override {
    if (a) a->publish_raw(channel, data, size, utime);
    if (b) b->publish_raw(channel, data, size, utime);
  }
};

// NODE:FROM_S:DURATION_S -> a silence window of simulated time.
polibot::sim::CanSilence silence_arg(const std::string& text) {
  const size_t a = text.find(':'), b = text.rfind(':');
  polibot::sim::CanSilence s;
  if (a == std::string::npos || a == b ||
      !polibot::sim::parse_can_node(text.substr(0, a).c_str(), s.node))
    throw std::runtime_error(
        "--silence-can wants NODE:FROM_S:DURATION_S with NODE one of "
        "motor_left, motor_right, imu, loadcell; got '" +
        text + "'");
  const double from = number_arg("--silence-can", text.substr(a + 1, b - a - 1));
  const double dur = number_arg("--silence-can", text.substr(b + 1));
  if (from < 0 || dur < 0 || from + dur > 1e6)
    throw std::runtime_error("--silence-can: FROM_S and DURATION_S must be in [0, 1e6] s");
  s.from_us = std::llround(from * 1e6);
  s.until_us = std::llround((from + dur) * 1e6);
  return s;
}

int usage() {
  std::fprintf(
      stderr,
      "usage: polibot-sim --scenario FILE|NAME [--params FILE] [--world FILE] [--can URL|none]\n"
      "                   [--lcm URL|none]\n"
      "                   [--mode realtime|lockstep] [--duration S] [--speed-factor X]\n"
      "                   [--candump FILE] [--lcm-log FILE]\n"
      "                   [--no-pose] [--pose-fix-rate HZ] [--pose-fix-noise M]\n"
      "                   [--pose-fix-yaw-noise RAD] [--pose-fix-until S] [--truth-rate HZ]\n"
      "                   [--silence-can NODE:FROM_S:DURATION_S] [--patch-keyframe-s S]\n"
      "                   [--patch-rows-per-step N]   (realtime default 4; 0: patch in one step)\n"
      "                   [--output-queue-kib K]   (realtime sends off the step thread; 0: in it)\n"
      "                   [--rt-priority P]   (SCHED_FIFO priority of the stepping thread)\n"
      "       polibot-sim --scenario FILE|NAME --print-planner-params   (the scenario's\n"
      "                   planner_params as an absolute path, or an empty line; no run)\n"
      "       polibot-sim --scenario FILE|NAME --print-terrain-files   (two lines: the dtm\n"
      "                   terrain's dtm_file and material_file, absolute or "
      "${POLIBOT_MAP_DIR}/...)\n"
      "       polibot-sim validate --json FILE [--reduced] [--scenario-dir DIR] [--params FILE]\n"
      "                            [--png-dir DIR | --no-png]   (PNGs: validate_<scenario>.png)\n"
      "                            [--physics-dt S]   (every scenario at this step: "
      "convergence)\n"
      "                            [--only NAME[,NAME...]]   (static bump ditch step iso_f "
      "strips_0.1 strips_0.2)\n");
  return 2;
}

int validate(int argc, char** argv) {
  polibot::sim::ValidationOptions o;
  o.scenario_dir = polibot::core::find_share("scenarios");
  o.params_path = polibot::sim::default_params_path();
  o.reference_json = polibot::core::find_share("data/thesis-reference.json");
  std::string json_path, png_dir;
  bool no_png = false;
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) throw std::runtime_error(a + ": missing value");
      return argv[++i];
    };
    if (a == "--json")
      json_path = next();
    else if (a == "--reduced")
      o.reduced = true;
    else if (a == "--scenario-dir")
      o.scenario_dir = next();
    else if (a == "--params")
      o.params_path = next();
    else if (a == "--reference")
      o.reference_json = next();
    else if (a == "--png-dir")
      png_dir = next();
    else if (a == "--no-png")
      no_png = true;
    else if (a == "--only") {  // comma-separated scenario names (calibration: static only)
      std::stringstream ss(next());
      for (std::string n; std::getline(ss, n, ',');) o.only.push_back(n);
    } else if (a == "--physics-dt") {  // convergence checks: every scenario at this step
      const std::string v = next();
      char* end = nullptr;
      o.physics_dt_s = std::strtod(v.c_str(), &end);
      if (end == v.c_str() || *end != '\0' || !(o.physics_dt_s >= 1e-5 && o.physics_dt_s <= 0.01))
        throw std::runtime_error("--physics-dt: '" + v + "' is not a step in 1e-5 .. 0.01 s");
    } else
      return usage();
  }
  if (json_path.empty()) return usage();
  // One PNG per scenario, next to the JSON unless told otherwise.
  if (!no_png)
    o.png_dir =
        !png_dir.empty() ? png_dir : std::filesystem::absolute(json_path).parent_path().string();
  const std::string js = polibot::sim::run_validation(o);
  std::ofstream f(json_path);
  if (!f) throw std::runtime_error("cannot write " + json_path);
  f << js;
  return 0;
}

// Command line of a run (see the file comment).
struct RunArgs {
  std::string scenario_path, params_path, world_path;
  std::string can_url = polibot::can_bus::kDefaultBusUrl,
              lcm_url = "udpm://239.255.76.67:7667?ttl=0";
  std::string mode = "realtime", candump_path, lcm_log_path;
  double duration = -1.0, speed_factor = 1.0;
  polibot::sim::PoseOutput pose_output;
  polibot::sim::CanSilence silence;
  double patch_keyframe_s = -1.0;   // < 0: the params file's
  double patch_rows_per_step = -1;  // < 0: 4 in realtime, 0 (whole patch in one step) in lockstep
  double output_queue_kib = 8192;   // realtime output ring; 0: send inside the step
  double rt_priority = 0;           // SCHED_FIFO priority of the stepping thread; 0: default
  bool print_planner_params = false, print_terrain_files = false;  // print and exit (no run)
};

// false: unknown flag (usage).
bool parse_run_args(int argc, char** argv, RunArgs& r) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) throw std::runtime_error(a + ": missing value");
      return argv[++i];
    };
    if (a == "--scenario")
      r.scenario_path = next();
    else if (a == "--params")
      r.params_path = next();
    else if (a == "--world")
      r.world_path = next();
    else if (a == "--can")
      r.can_url = next();
    else if (a == "--lcm")
      r.lcm_url = next();
    else if (a == "--mode")
      r.mode = next();
    else if (a == "--duration")
      r.duration = number_arg(a, next());
    else if (a == "--speed-factor")
      r.speed_factor = number_arg(a, next());
    else if (a == "--candump")
      r.candump_path = next();
    else if (a == "--lcm-log")
      r.lcm_log_path = next();
    else if (a == "--no-pose")
      r.pose_output.publish_pose = false;
    else if (a == "--pose-fix-rate")
      r.pose_output.fix_rate_hz = std::stod(next());
    else if (a == "--pose-fix-noise")
      r.pose_output.fix_noise_m = std::stod(next());
    else if (a == "--pose-fix-yaw-noise")
      r.pose_output.fix_yaw_noise_rad = std::stod(next());
    else if (a == "--pose-fix-until")
      r.pose_output.fix_until_s = std::stod(next());
    else if (a == "--truth-rate")
      r.pose_output.truth_rate_hz = number_arg(a, next());
    else if (a == "--silence-can")
      r.silence = silence_arg(next());
    else if (a == "--patch-keyframe-s")
      r.patch_keyframe_s = number_arg(a, next());
    else if (a == "--patch-rows-per-step")
      r.patch_rows_per_step = number_arg(a, next());
    else if (a == "--output-queue-kib")
      r.output_queue_kib = number_arg(a, next());
    else if (a == "--rt-priority")
      r.rt_priority = number_arg(a, next());
    else if (a == "--print-planner-params")
      r.print_planner_params = true;
    else if (a == "--print-terrain-files")
      r.print_terrain_files = true;
    else
      return false;
  }
  return true;
}

struct LoopStats {
  int64_t steps = 0;
  int64_t overruns = 0;  // steps whose wall time x speed factor exceeded the physics step
  // Realtime only: steps by wall time, bucket k = [2^(k+3), 2^(k+4)) us (k 0: < 16 us, last: all
  // above), so a reader tells compute-bound overruns (just over the budget) from preemption
  // (a time slice of another process: milliseconds).
  static constexpr int kBuckets = 12;
  int64_t step_hist[kBuckets] = {};
  int64_t sensor_overruns = 0;  // of the overruns: on a sensor step (sensing + all sends)
  int64_t frames = 0;           // 10 ms pacing frames
  int64_t late_frames = 0;      // frames that ended after their wall-clock target (world behind)
  void add_step(int64_t us) {
    int k = 0;
    while (k < kBuckets - 1 && us >= (int64_t{16} << k)) ++k;
    ++step_hist[k];
  }
};

// The stepping loop: CAN in, one step, timing / overruns into the health message, pacing.
// fifo: the stepping thread runs at SCHED_FIFO. Then a frame that ends behind the wall clock
// still sleeps a quarter of its wall time (the catch-up takes at most ~80 % of the core), so a
// simulator that cannot keep the pace on a loaded machine slows down instead of starving the
// processes that share its core (with the default scheduler the kernel does that).
LoopStats run_loop(polibot::sim::Simulation& sim, polibot::can_bus::CanTransport* transport,
                   polibot::core::CanSink& bus, polibot::core::MessageSink* out,
                   polibot::core::OutputQueue* queue, bool realtime, double speed_factor,
                   bool fifo) {
  CanFrame rx[64];
  const auto wall0 = std::chrono::steady_clock::now();
  auto last_rtf_wall = wall0;
  int64_t last_rtf_sim = 0;
  polibot::core::TimingStats timing;
  LoopStats st;
  while (!sim.done() && !g_stop.load()) {
    const auto s0 = std::chrono::steady_clock::now();
    if (transport) {
      const int n = transport->receive(rx, 64, 0);
      for (int i = 0; i < n; ++i) sim.receive_can(rx[i]);
    }
    sim.step(&bus, out);
    const int64_t step_us =
        std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now() - s0)
            .count();
    timing.add(step_us);
    ++st.steps;
    if (realtime) {
      st.add_step(step_us);
      if (step_us * speed_factor > sim.step_us()) {
        ++st.overruns;
        if (sim.now_us() % 10000 == 0) ++st.sensor_overruns;
      }
    }
    if (sim.now_us() % 1000000 == 0) {  // report interval of the health message
      rusage ru{};
      getrusage(RUSAGE_SELF, &ru);
      sim.set_timing(static_cast<int32_t>(timing.percentile(50)),
                     static_cast<int32_t>(timing.percentile(99)),
                     static_cast<int32_t>(timing.max_us()), st.overruns,
                     ru.ru_utime.tv_sec + ru.ru_stime.tv_sec +
                         1e-6 * (ru.ru_utime.tv_usec + ru.ru_stime.tv_usec),
                     ru.ru_maxrss);
      timing.reset();
    }
    if (sim.now_us() % 10000 == 0) {
      const auto now = std::chrono::steady_clock::now();
      const double dw = std::chrono::duration<double>(now - last_rtf_wall).count();
      if (dw >= 1.0) {
        sim.set_realtime_factor((sim.now_us() - last_rtf_sim) * 1e-6 / dw);
        last_rtf_wall = now;
        last_rtf_sim = sim.now_us();
      }
      if (realtime) {
        const auto target =
            wall0 + std::chrono::microseconds(static_cast<int64_t>(sim.now_us() / speed_factor));
        if (queue) queue->wake();  // the sends of this 10 ms frame, while we sleep
        ++st.frames;
        if (now > target) {
          ++st.late_frames;
          if (fifo)
            std::this_thread::sleep_for(
                std::chrono::microseconds(static_cast<int64_t>(0.25 * 10000 / speed_factor)));
        } else {
          std::this_thread::sleep_until(target);
        }
      }
    }
  }
  return st;
}

}  // namespace

// Where the simulator's frames and messages go: CAN transport + candump log, live LCM + the
// simulator's own LCM log, and in realtime mode the OutputQueue in front of them. Members are
// declared in construction order (the queue last: it is destroyed, drained, first).
struct Outputs {
  std::unique_ptr<polibot::can_bus::CanTransport> transport;
  std::unique_ptr<polibot::can_bus::CandumpLogWriter> candump;
  BusSink bus;
  std::unique_ptr<lcm::LCM> lcm;
  std::unique_ptr<polibot::core::LcmSink> lcm_sink;
  std::unique_ptr<polibot::core::LcmLogSink> log_sink;
  TeeSink tee;
  std::unique_ptr<polibot::core::OutputQueue> queue;
  polibot::core::CanSink* can = nullptr;       // what the loop sends frames to
  polibot::core::MessageSink* msgs = nullptr;  // what the loop publishes to (null: nowhere)
};

void open_outputs(const RunArgs& args, Outputs& o) {
  if (args.can_url != "none") o.transport = polibot::can_bus::open_can_transport(args.can_url);
  if (!args.candump_path.empty())
    o.candump = std::make_unique<polibot::can_bus::CandumpLogWriter>(args.candump_path, "vcan0");
  o.bus.transport = o.transport.get();
  o.bus.log = o.candump.get();
  if (args.lcm_url != "none") {
    o.lcm = std::make_unique<lcm::LCM>(args.lcm_url);
    if (!o.lcm->good()) throw std::runtime_error("LCM init failed for " + args.lcm_url);
    o.lcm_sink = std::make_unique<polibot::core::LcmSink>(*o.lcm);
  }
  if (!args.lcm_log_path.empty())
    o.log_sink = std::make_unique<polibot::core::LcmLogSink>(args.lcm_log_path);
  o.tee.a = o.lcm_sink.get();
  o.tee.b = o.log_sink.get();
  o.can = &o.bus;
  o.msgs = (o.tee.a || o.tee.b) ? &o.tee : nullptr;
  // Realtime: the sends leave the stepping thread through a fixed ring drained by one I/O thread
  // (polibot::core::OutputQueue), so a sensor step does not pay 7 CAN + 2-3 LCM send syscalls
  // inside its 125 us slot (1 ms at 8x). Lockstep keeps the sends in the step (same bytes either
  // way; the queue keeps the order). Default 8 MiB: ~80 full terrain patches;
  // --output-queue-kib 0 sends inside the step (the trade-off in sim/README.md). The transport's
  // send (I/O thread) and receive (stepping thread) touch disjoint state.
  if (!(args.output_queue_kib == 0 ||
        (args.output_queue_kib >= 4 && args.output_queue_kib <= 1 << 20)))
    throw std::runtime_error("--output-queue-kib: 0 (no queue) or 4..1048576");
  if (args.mode == "realtime" && args.output_queue_kib > 0) {
    o.queue = std::make_unique<polibot::core::OutputQueue>(
        static_cast<size_t>(args.output_queue_kib) << 10, &o.bus, o.msgs);
    o.can = &o.queue->can_sink();
    if (o.msgs) o.msgs = &o.queue->message_sink();
  }
}

// The simulator is the world: on a machine it shares with the stack it must not be preempted by
// the processes it wakes with every frame. Applied to this thread only, after the output queue's
// I/O thread exists (that one keeps the default scheduler: its latency matters less).
// Returns whether the stepping thread runs at SCHED_FIFO.
bool set_scheduling(const RunArgs& args) {
  if (!(args.rt_priority >= 0 && args.rt_priority <= 99))
    throw std::runtime_error("--rt-priority: 0 (default scheduler) or 1..99");
  bool fifo = false;
  if (args.rt_priority > 0) {
    const polibot::core::RealtimeResult rt =
        polibot::core::setup_realtime(false, static_cast<int>(args.rt_priority));
    if (!rt.warnings.empty()) std::fprintf(stderr, "polibot-sim: %s\n", rt.warnings.c_str());
    fifo = rt.fifo_scheduling;
  }
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  return fifo;
}

// One line: step wall times by bucket, and the 10 ms frames that ended behind the wall clock.
void report_step_histogram(const LoopStats& loop) {
  std::fprintf(stderr, "polibot-sim: step wall time (us):");
  for (int k = 0; k < LoopStats::kBuckets; ++k) {
    if (loop.step_hist[k] == 0) continue;
    if (k == LoopStats::kBuckets - 1)
      std::fprintf(stderr, " >=%d:%lld", 8 << k, static_cast<long long>(loop.step_hist[k]));
    else
      std::fprintf(stderr, " <%d:%lld", 16 << k, static_cast<long long>(loop.step_hist[k]));
  }
  std::fprintf(stderr,
               "; %lld of the overruns on a sensor step; %lld of %lld 10 ms frames ended behind "
               "the wall clock\n",
               static_cast<long long>(loop.sensor_overruns),
               static_cast<long long>(loop.late_frames), static_cast<long long>(loop.frames));
}

// Drains and closes every output (whole records only), then reports the run on stderr.
void close_and_report(const RunArgs& args, const polibot::sim::Simulation& sim,
                      const std::string& name, const LoopStats& loop, Outputs& o, double wall) {
  if (o.queue) {
    o.queue->drain();
    std::fprintf(stderr,
                 "polibot-sim: output queue: %lld records, high water %zu of %zu KiB, %lld waits "
                 "for space\n",
                 static_cast<long long>(o.queue->records()), o.queue->high_water_bytes() >> 10,
                 o.queue->capacity_bytes() >> 10, static_cast<long long>(o.queue->waits()));
    o.queue.reset();  // joins the I/O thread: every frame and message has been sent
  }
  if (args.mode == "realtime")
    std::fprintf(stderr, "polibot-sim: %lld of %lld steps over their %.0f us budget (%.2f %%)\n",
                 static_cast<long long>(loop.overruns), static_cast<long long>(loop.steps),
                 sim.step_us() / args.speed_factor,
                 loop.steps > 0 ? 100.0 * static_cast<double>(loop.overruns) / loop.steps : 0.0);
  if (args.mode == "realtime") report_step_histogram(loop);
  if (o.candump) o.candump->flush();
  o.candump.reset();   // closes the candump log
  o.log_sink.reset();  // closes the LCM log (whole events only)
  if (g_stop.load()) std::fprintf(stderr, "polibot-sim: stopped by signal\n");
  if (args.silence.until_us > args.silence.from_us)
    std::fprintf(stderr, "polibot-sim: CAN node silenced %.1f..%.1f s: %llu frames not sent\n",
                 args.silence.from_us * 1e-6, args.silence.until_us * 1e-6,
                 static_cast<unsigned long long>(sim.frames_silenced()));
  std::fprintf(stderr,
               "polibot-sim: terrain patches: %lld keyframes, %lld deltas, %lld finished early "
               "(the next came due)\n",
               static_cast<long long>(sim.patch_keyframes()),
               static_cast<long long>(sim.patch_deltas()),
               static_cast<long long>(sim.patch_catchups()));
  std::fprintf(stderr,
               "polibot-sim: %s %.1f s simulated in %.2f s wall (RTF %.1f), %llu CAN frames, %llu "
               "commands\n",
               name.c_str(), sim.now_us() * 1e-6, wall, sim.now_us() * 1e-6 / wall,
               static_cast<unsigned long long>(sim.frames_sent()),
               static_cast<unsigned long long>(sim.commands_received()));
}

int main(int argc, char** argv) try {
  if (argc >= 2 && std::strcmp(argv[1], "validate") == 0) return validate(argc, argv);
  RunArgs args;
  if (!parse_run_args(argc, argv, args)) return usage();
  const polibot::sim::PoseOutput& pose_output = args.pose_output;
  std::string scenario_path = args.scenario_path, params_path = args.params_path;
  if (scenario_path.empty() || (args.mode != "realtime" && args.mode != "lockstep") ||
      args.speed_factor <= 0)
    return usage();

  // A scenario is a file, or the name of a shipped one (share/polibot/scenarios/NAME.yaml).
  if (!std::filesystem::exists(scenario_path) && scenario_path.find('/') == std::string::npos)
    scenario_path = polibot::core::find_share("scenarios/" + scenario_path + ".yaml");
  if (params_path.empty()) params_path = polibot::sim::default_params_path();
  polibot::sim::Scenario sc = polibot::sim::load_scenario(scenario_path, args.world_path);
  // For bash tools (make_stack.sh): what the scenario says about its site, no simulation.
  if (args.print_planner_params || args.print_terrain_files) {
    if (args.print_planner_params) std::printf("%s\n", sc.planner_params_path.c_str());
    if (args.print_terrain_files)
      std::printf("%s\n%s\n", sc.site_dtm_file.c_str(), sc.site_material_file.c_str());
    return 0;
  }
  if (args.duration > 0) sc.duration_s = args.duration;
  polibot::sim::SimParams params = polibot::sim::load_sim_params(params_path);
  if (args.patch_keyframe_s >= 0) params.patch_keyframe_s = args.patch_keyframe_s;
  polibot::sim::Simulation sim(sc, params);
  if (!(pose_output.fix_rate_hz >= 0 && pose_output.fix_noise_m >= 0 &&
        pose_output.fix_yaw_noise_rad >= 0))
    throw std::runtime_error("--pose-fix-*: rates and noise must be >= 0");
  if (!(pose_output.truth_rate_hz >= 0 && pose_output.truth_rate_hz <= params.sensor_rate_hz))
    throw std::runtime_error("--truth-rate: 0 (every sensor tick) or up to the sensor rate");
  sim.set_pose_output(pose_output);
  sim.set_can_silence(args.silence);
  // Realtime: the 2 Hz patch's 25,600 terrain samples (~0.6 ms) spread over 40 steps of the
  // 125 us budget at 8x instead of one; lockstep keeps it in one step (the same bytes as ever).
  const double rows = args.patch_rows_per_step >= 0 ? args.patch_rows_per_step
                      : args.mode == "realtime"     ? 4
                                                    : 0;
  if (!(rows >= 0 && rows <= polibot::msgs::kPatchMaxCells && rows == std::floor(rows)))
    throw std::runtime_error("--patch-rows-per-step: an integer 0..patch cells");
  sim.set_patch_rows_per_step(static_cast<int>(rows));

  Outputs out;
  open_outputs(args, out);
  const bool fifo = set_scheduling(args);
  const auto wall0 = std::chrono::steady_clock::now();
  const LoopStats loop = run_loop(sim, out.transport.get(), *out.can, out.msgs, out.queue.get(),
                                  args.mode == "realtime", args.speed_factor, fifo);
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  close_and_report(args, sim, sc.name, loop, out, wall);
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "polibot-sim: %s\n", e.what());
  return 1;
}
