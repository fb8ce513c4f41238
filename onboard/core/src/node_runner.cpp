#include "polibot/core/node_runner.hpp"

#include <poll.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <lcm/lcm-cpp.hpp>
#include <polibot/clock_t.hpp>
#include <polibot/health_t.hpp>

#include "polibot/can_bus/can_transport.hpp"
#include "polibot/core/alloc_counter.hpp"
#include "polibot/core/clock.hpp"
#include "polibot/core/lcm_sinks.hpp"
#include "polibot/core/realtime.hpp"
#include "polibot/core/resources.hpp"
#include "polibot/core/ring_buffer.hpp"
#include "polibot/core/timing_stats.hpp"
#include "polibot/core/world.hpp"
#include "polibot/msgs/channels.hpp"

namespace polibot::core {
namespace {

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop.store(true); }

constexpr int kMaxCounters = 64;
constexpr int kCanBatch = 64;
constexpr int64_t kHealthPeriodUs = 1000000;

// Routes raw LCM messages to the node; POLIBOT_CLOCK also drives the simulation clock.
class LcmRouter {
 public:
  LcmRouter(Node& node, ManualClock* sim_clock, const Clock& clock)
      : node_(node), sim_clock_(sim_clock), clock_(clock) {}
  // C-API callback: the C++ wrapper builds a std::string per message (a heap allocation on every
  // receive); the C API hands us the channel as const char*, so receiving allocates nothing.
  static void on_message(const lcm_recv_buf_t* rbuf, const char* channel, void* self) {
    static_cast<LcmRouter*>(self)->route(rbuf, channel);
  }
  void route(const lcm_recv_buf_t* rbuf, const char* channel) {
    if (sim_clock_ && std::strcmp(channel, msgs::kClock) == 0) {
      polibot::clock_t msg;
      if (msg.decode(rbuf->data, 0, static_cast<int>(rbuf->data_size)) > 0) {
        if (sim_clock_->set(msg.utime) == TimeGate::Verdict::kResync) resynced_ = true;
      } else {
        ++clock_decode_errors_;
      }
      if (!node_subscribed_to_clock_) return;
    }
    node_.on_lcm(channel, static_cast<const uint8_t*>(rbuf->data),
                 static_cast<int>(rbuf->data_size), clock_.now_us());
  }
  bool node_subscribed_to_clock_ = false;
  bool resynced_ = false;  // the sim clock took a new time base: the runner restarts its schedule
  int64_t clock_decode_errors_ = 0;

 private:
  Node& node_;
  ManualClock* sim_clock_;
  const Clock& clock_;
};

class NullCanSink final : public CanSink {
 public:
  bool send(const can::CanFrame&) override {
    ++dropped;
    return false;
  }
  int64_t dropped = 0;
};

class TransportCanSink final : public CanSink {
 public:
  explicit TransportCanSink(can_bus::CanTransport& t) : transport_(t) {}
  bool send(const can::CanFrame& frame) override { return transport_.send(frame); }

 private:
  can_bus::CanTransport& transport_;
};

void usage(const char* process_name) {
  std::fprintf(
      stderr,
      "usage: %s [--params FILE] [--world FILE] [--lcm URL] [--can URL]\n"
      "                  [--clock system|sim] [--duration S] [--rt-priority P] [--no-mlock]\n"
      "                  [--max-clock-jump S]\n"
      "  --params default: <config folder>/<process>.yaml; --world default:\n"
      "  <config folder>/world.yaml. Config folder: $POLIBOT_CONFIG_DIR, <exe>/../etc/polibot\n"
      "  or <exe>/../../etc/polibot; share folder: $POLIBOT_SHARE_DIR or <exe>/../share/polibot\n",
      process_name);
}

// Strict number parsing for the command line: the whole text, finite, within [lo, hi].
bool parse_number(const std::string& text, double lo, double hi, double* out) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || !std::isfinite(v) || v < lo || v > hi) return false;
  *out = v;
  return true;
}

// Copies text into a string with reserved capacity without allocating (truncates).
void assign_truncated(std::string& s, const char* text) {
  s.assign(text, std::min(std::strlen(text), s.capacity()));
}

// The process around one node: init (LCM, clocks, CAN, the health message), then a loop that reads
// the clock, runs the steps that are due (inputs -> step -> timing), reports health and waits for
// input. Everything the loop touches is made in the constructor or open(): the loop allocates only
// inside the node's own callbacks.
class NodeLoop {
 public:
  NodeLoop(Node& node, const NodeRunnerOptions& options)
      : node_(node),
        options_(options),
        lcm_(options.lcm_url),
        sim_clock_(static_cast<int64_t>(options.max_clock_jump_s * 1e6)),
        clock_(options.sim_clock ? static_cast<const Clock&>(sim_clock_) : system_clock_),
        router_(node, options.sim_clock ? &sim_clock_ : nullptr, clock_),
        lcm_sink_(lcm_),
        period_(node.period_us()),
        duration_us_(static_cast<int64_t>(options.duration_s * 1e6)) {}
  // 0, or the exit code when LCM or the CAN transport cannot be opened.
  int open();
  void run();

 private:
  void subscribe();
  int open_can();
  void init_health();
  int64_t read_clock() const;
  void update_schedule(int64_t now);
  void run_due_steps(int64_t now, NodeOutputs& outputs);
  void deliver_pending_can(int64_t until_us);
  int64_t timed_step(NodeOutputs& outputs);
  void record_step(int64_t dt, int64_t now);
  void publish_health(int64_t now);
  void fill_health_counters();
  void set_health_state();
  void wait_for_input();
  void receive_can();

  Node& node_;
  const NodeRunnerOptions& options_;
  lcm::LCM lcm_;
  SystemClock system_clock_;
  ManualClock sim_clock_;
  const Clock& clock_;
  LcmRouter router_;
  LcmSink lcm_sink_;
  NullCanSink null_can_;
  CanSink* can_sink_ = &null_can_;
  std::unique_ptr<can_bus::CanTransport> transport_;
  std::unique_ptr<TransportCanSink> transport_sink_;
  can::CanFrame frames_[kCanBatch];
  bool bus_has_sim_time_ = false;
  RingBuffer<can::CanFrame> pending_{8192};
  int64_t pending_overflow_ = 0;
  // Health message prepared at init: only numbers change in the loop.
  polibot::health_t health_;
  Counter counters_[kMaxCounters];
  int n_counters_ = 0;

  TimingStats stats_;
  const int64_t period_;
  int64_t steps_ = 0, overruns_ = 0, allocs_in_steps_ = 0;
  int64_t start_time_ = -1, next_step_ = -1, next_health_ = -1;
  int64_t system_clock_backwards_ = 0, last_clock_rejects_ = 0;
  const int64_t duration_us_;
};

int NodeLoop::open() {
  if (!lcm_.good()) {
    std::fprintf(stderr, "[%s] error: cannot open LCM provider '%s'\n", node_.name(),
                 options_.lcm_url.c_str());
    return 2;
  }
  subscribe();
  if (const int rc = open_can(); rc != 0) return rc;
  init_health();
  return 0;
}

void NodeLoop::subscribe() {
  // Subscriptions (and their regex compilation) happen here, at init, never in the loop.
  for (const auto& ch : node_.lcm_channels()) {
    if (ch == msgs::kClock) router_.node_subscribed_to_clock_ = true;
    lcm_subscription_t* sub =
        lcm_subscribe(lcm_.getUnderlyingLCM(), ch.c_str(), &LcmRouter::on_message, &router_);
    lcm_subscription_set_queue_capacity(sub, msgs::subscriber_queue_capacity(ch.c_str()));
  }
  if (options_.sim_clock && !router_.node_subscribed_to_clock_) {
    lcm_subscription_t* sub =
        lcm_subscribe(lcm_.getUnderlyingLCM(), msgs::kClock, &LcmRouter::on_message, &router_);
    lcm_subscription_set_queue_capacity(sub, msgs::subscriber_queue_capacity(msgs::kClock));
  }
}

int NodeLoop::open_can() {
  try {
    // A node that only sends (the planner's drive commands) must not keep an unread queue of
    // every frame on the bus: it fills, and the kernel then drops (and counts) each later frame.
    transport_ = can_bus::open_can_transport(
        options_.can_url, node_.wants_can() ? can_bus::CanDirection::kSendAndReceive
                                            : can_bus::CanDirection::kSendOnly);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "[%s] error: CAN transport '%s': %s\n", node_.name(),
                 options_.can_url.c_str(), e.what());
    return 2;
  }
  transport_sink_ = std::make_unique<TransportCanSink>(*transport_);
  can_sink_ = transport_sink_.get();
  // In sim-clock mode frames are delivered in time order up to each step time (like replay), so a
  // step at sim time T sees exactly the frames stamped <= T however the OS interleaves the LCM
  // clock and the CAN datagrams. The user-space bus carries the sender's (simulation) timestamps;
  // SocketCAN stamps with the kernel's wall clock, so there frames get the sim time of arrival.
  bus_has_sim_time_ = options_.can_url.rfind("udpbus:", 0) == 0;
  return 0;
}

void NodeLoop::init_health() {
  health_.process = node_.name();
  health_.pid = static_cast<int32_t>(getpid());
  health_.period_us = node_.period_us();
  n_counters_ = node_.counters(counters_, kMaxCounters);
  constexpr int kRunnerCounters = 10;
  health_.n_counters = n_counters_ + kRunnerCounters;
  health_.counter_names.reserve(health_.n_counters);
  for (int i = 0; i < n_counters_; ++i) health_.counter_names.push_back(counters_[i].name);
  health_.counter_names.push_back("lcm_publish_failures");
  health_.counter_names.push_back("clock_backwards");
  health_.counter_names.push_back("clock_jumps_rejected");
  health_.counter_names.push_back("clock_resyncs");
  health_.counter_names.push_back("clock_decode_errors");
  // The CAN transport's own counts (malformed datagrams / lines, lost frames, send failures).
  health_.counter_names.push_back("can_transport_rx");
  health_.counter_names.push_back("can_transport_rx_malformed");
  health_.counter_names.push_back("can_transport_dropped");
  health_.counter_names.push_back("can_transport_tx_errors");
  health_.counter_names.push_back("can_pending_overflow");
  health_.counter_values.assign(health_.n_counters, 0);
  health_.detail.reserve(256);
}

void NodeLoop::run() {
  NodeOutputs outputs{lcm_sink_, *can_sink_};
  std::fprintf(stderr, "[%s] running: period %lld us, clock %s, lcm %s, can %s\n", node_.name(),
               static_cast<long long>(period_), options_.sim_clock ? "sim" : "system",
               options_.lcm_url.c_str(), options_.can_url.c_str());
  while (!g_stop.load()) {
    const int64_t now = read_clock();
    update_schedule(now);
    run_due_steps(now, outputs);
    if (next_health_ >= 0 && now >= next_health_) publish_health(now);
    if (duration_us_ > 0 && next_step_ >= 0 && now - start_time_ >= duration_us_) break;
    wait_for_input();
  }
  std::fprintf(stderr, "[%s] stopped after %lld steps (%lld overruns, %lld allocations in steps)\n",
               node_.name(), static_cast<long long>(steps_), static_cast<long long>(overruns_),
               static_cast<long long>(allocs_in_steps_));
}

int64_t NodeLoop::read_clock() const {
  int64_t now = clock_.now_us();
  if (options_.sim_clock && now == 0) now = -1;  // no POLIBOT_CLOCK yet
  return now;
}

void NodeLoop::update_schedule(int64_t now) {
  if (now >= 0 && next_step_ < 0) {
    start_time_ = now;
    next_step_ = now;
    next_health_ = now + kHealthPeriodUs;
  }
  if (router_.resynced_ && now >= 0) {
    // The simulation clock took a new base (a restarted simulator): start the schedule there
    // instead of stepping through the gap or waiting for the old time to come back.
    router_.resynced_ = false;
    start_time_ = now - (next_step_ - start_time_);  // --duration counts node time across it
    next_step_ = now;
    next_health_ = now + kHealthPeriodUs;
  }
  if (!options_.sim_clock && next_step_ >= 0 && next_step_ - now > 10 * period_) {
    // The wall clock was set back (NTP, operator): resynchronise instead of freezing until the
    // old time comes back; counted as a clock backwards step.
    ++system_clock_backwards_;
    next_step_ = now;
    next_health_ = now + kHealthPeriodUs;
  }
}

void NodeLoop::run_due_steps(int64_t now, NodeOutputs& outputs) {
  // Step at every period boundary that has passed (sim time may jump several periods).
  int guard = 0;
  while (next_step_ >= 0 && now >= next_step_ && guard++ < 100) {
    deliver_pending_can(next_step_);
    const int64_t dt = timed_step(outputs);
    record_step(dt, now);
  }
}

void NodeLoop::deliver_pending_can(int64_t until_us) {
  can::CanFrame f;
  while (!pending_.empty() && pending_.oldest().timestamp_us <= until_us && pending_.pop(f))
    node_.on_can(f);
}

// One step at next_step_; returns its duration (us, monotonic) and counts its heap allocations.
int64_t NodeLoop::timed_step(NodeOutputs& outputs) {
  const int64_t t0 = SystemClock::monotonic_us();
  AllocationScope scope;
  node_.step(next_step_, outputs);
  allocs_in_steps_ += static_cast<int64_t>(scope.allocations());
  return SystemClock::monotonic_us() - t0;
}

void NodeLoop::record_step(int64_t dt, int64_t now) {
  stats_.add(dt);
  ++steps_;
  if (dt > period_) ++overruns_;
  next_step_ += period_;
  if (!options_.sim_clock && now - next_step_ > 10 * period_) {
    overruns_ += (now - next_step_) / period_;  // fell far behind: skip, count, resync
    next_step_ = now + period_;
  }
}

void NodeLoop::publish_health(int64_t now) {
  next_health_ += kHealthPeriodUs;
  fill_health_counters();
  health_.utime = now;
  health_.steps = steps_;
  health_.overruns = overruns_;
  health_.latency_p50_us = static_cast<int32_t>(stats_.percentile(50));
  health_.latency_p99_us = static_cast<int32_t>(stats_.percentile(99));
  health_.latency_max_us = static_cast<int32_t>(stats_.max_us());
  health_.cpu_s = process_cpu_seconds();
  health_.max_rss_kb = process_max_rss_kb();
  health_.heap_allocs_in_steps = allocs_in_steps_;
  set_health_state();
  lcm_sink_.publish(msgs::kHealth, health_);
  stats_.reset();
}

void NodeLoop::fill_health_counters() {
  const int n = node_.counters(counters_, kMaxCounters);
  for (int i = 0; i < std::min(n, n_counters_); ++i) health_.counter_values[i] = counters_[i].value;
  health_.counter_values[n_counters_] = lcm_sink_.failures();
  int k = n_counters_ + 1;
  health_.counter_values[k++] = sim_clock_.backwards_count() + system_clock_backwards_;
  health_.counter_values[k++] = sim_clock_.jump_count();
  health_.counter_values[k++] = sim_clock_.resync_count();
  health_.counter_values[k++] = router_.clock_decode_errors_;
  const can_bus::CanTransport::Stats ts = transport_->stats();
  health_.counter_values[k++] = static_cast<int64_t>(ts.rx);
  health_.counter_values[k++] = static_cast<int64_t>(ts.rx_errors);
  health_.counter_values[k++] = static_cast<int64_t>(ts.dropped);
  health_.counter_values[k++] = static_cast<int64_t>(ts.tx_errors);
  health_.counter_values[k++] = pending_overflow_;
}

void NodeLoop::set_health_state() {
  // Degraded, with the reason: the node cannot make progress, steps allocate or overrun, or
  // the simulation clock was rejected since the last report.
  const int64_t clock_rejects = sim_clock_.jump_count() + sim_clock_.backwards_count();
  const char* problem = node_.health_problem();
  health_.state = polibot::health_t::STATE_DEGRADED;
  if (problem) {
    assign_truncated(health_.detail, problem);
  } else if (clock_rejects > last_clock_rejects_) {
    assign_truncated(health_.detail, "simulation clock jumps rejected (POLIBOT_CLOCK)");
  } else if (allocs_in_steps_ > 0) {
    assign_truncated(health_.detail, "heap allocations inside steps");
  } else if (overruns_ > steps_ / 10) {
    assign_truncated(health_.detail, "more than 10 % of the steps overran their period");
  } else {
    health_.state = polibot::health_t::STATE_OK;
    health_.detail.clear();
  }
  last_clock_rejects_ = clock_rejects;
}

void NodeLoop::wait_for_input() {
  // Wait for input until the next step is due (system clock) or for the next message (sim).
  int timeout_ms = 10;
  if (!options_.sim_clock && next_step_ >= 0)
    timeout_ms =
        static_cast<int>(std::clamp<int64_t>((next_step_ - clock_.now_us()) / 1000, 0, 10));
  pollfd fds[2];
  int nfds = 0;
  fds[nfds++] = pollfd{lcm_.getFileno(), POLLIN, 0};
  const bool read_can = node_.wants_can() && transport_->poll_fd() >= 0;
  if (read_can) fds[nfds++] = pollfd{transport_->poll_fd(), POLLIN, 0};
  const int ready = poll(fds, nfds, timeout_ms);
  if (ready <= 0) return;
  // Everything that is there now: all LCM messages (the sim clock advances), then every CAN
  // frame (the simulator sends a tick's frames before that tick's clock message).
  if (fds[0].revents & POLLIN) {
    while (lcm_handle_timeout(lcm_.getUnderlyingLCM(), 0) > 0) {
    }
  }
  if (read_can) receive_can();
}

void NodeLoop::receive_can() {
  while (true) {
    const int n = transport_->receive(frames_, kCanBatch, 0);
    if (n <= 0) break;
    for (int i = 0; i < n; ++i) {
      if (!options_.sim_clock) {
        node_.on_can(frames_[i]);
        continue;
      }
      if (!bus_has_sim_time_) frames_[i].timestamp_us = clock_.now_us();
      if (pending_.full()) {
        can::CanFrame oldest;
        pending_.pop(oldest);
        node_.on_can(oldest);
        ++pending_overflow_;
      }
      pending_.push(frames_[i]);
    }
  }
}

}  // namespace

int run_node(Node& node, const NodeRunnerOptions& options) {
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);

  const RealtimeResult rt = setup_realtime(options.lock_memory, options.fifo_priority);
  if (!rt.warnings.empty())
    std::fprintf(stderr, "[%s] warning: %s\n", node.name(), rt.warnings.c_str());

  NodeLoop loop(node, options);
  if (const int rc = loop.open(); rc != 0) return rc;
  loop.run();
  return 0;
}

namespace {
// Parses the common flags; returns -1 to go on, else the exit code.
int parse_node_flags(int argc, char** argv, const char* process_name, NodeRunnerOptions& options,
                     std::string& world_path) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&](const char* flag) -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "%s: %s needs a value\n", process_name, flag);
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--params")
      options.params_path = value("--params");
    else if (a == "--world")
      world_path = value("--world");
    else if (a == "--lcm")
      options.lcm_url = value("--lcm");
    else if (a == "--can")
      options.can_url = value("--can");
    else if (a == "--clock") {
      const std::string m = value("--clock");
      if (m != "system" && m != "sim") {
        std::fprintf(stderr, "%s: --clock must be system or sim, got '%s'\n", process_name,
                     m.c_str());
        return 2;
      }
      options.sim_clock = m == "sim";
    } else if (a == "--duration" || a == "--rt-priority" || a == "--max-clock-jump") {
      const std::string text = value(a.c_str());
      double v = 0;
      const double hi = a == "--rt-priority" ? 99 : 1e9;
      const double lo = a == "--max-clock-jump" ? 1e-3 : 0;
      if (!parse_number(text, lo, hi, &v)) {
        std::fprintf(stderr, "%s: %s wants a number in [%g, %g], got '%s'\n", process_name,
                     a.c_str(), lo, hi, text.c_str());
        return 2;
      }
      if (a == "--duration")
        options.duration_s = v;
      else if (a == "--rt-priority")
        options.fifo_priority = static_cast<int>(v);
      else
        options.max_clock_jump_s = v;
    } else if (a == "--no-mlock")
      options.lock_memory = false;
    else if (a == "--help" || a == "-h") {
      usage(process_name);
      return 0;
    } else {
      std::fprintf(stderr, "%s: unknown argument '%s'\n", process_name, a.c_str());
      usage(process_name);
      return 2;
    }
  }
  return -1;
}

// A bare file name is looked up in the config folder (resources.hpp); a path is used as given.
std::string params_file(const std::string& given, const std::string& default_name) {
  if (!given.empty()) return given;
  return default_name.find('/') == std::string::npos ? find_config(default_name) : default_name;
}

int run_main(int argc, char** argv, const char* process_name_in, const std::string& default_params,
             const std::function<std::unique_ptr<Node>(ParamReader&, const std::string&)>& make) {
  // The program name, whether the caller passed "planner" or "polibot-planner" (the latter used
  // to print "polibot-polibot-planner").
  const std::string prog = std::strncmp(process_name_in, "polibot-", 8) == 0
                               ? std::string(process_name_in)
                               : "polibot-" + std::string(process_name_in);
  const char* process_name = prog.c_str();
  NodeRunnerOptions options;
  std::string world_path;
  const int rc = parse_node_flags(argc, argv, process_name, options, world_path);
  if (rc >= 0) return rc;
  std::unique_ptr<Node> node;
  try {
    options.params_path = params_file(options.params_path, default_params);
    ParamReader params = ParamReader::from_file(options.params_path);
    node = make(params, world_path);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: configuration error: %s\n", process_name, e.what());
    return 2;
  }
  return run_node(*node, options);
}
}  // namespace

int run_node_main(int argc, char** argv, const char* process_name,
                  const std::string& default_params, const NodeFactory& factory) {
  return run_main(argc, argv, process_name, default_params,
                  [&](ParamReader& p, const std::string&) { return factory(p); });
}

int run_node_main(int argc, char** argv, const char* process_name,
                  const std::string& default_params, const WorldNodeFactory& factory) {
  return run_main(
      argc, argv, process_name, default_params, [&](ParamReader& p, const std::string& world_path) {
        const World world = load_world(world_path.empty() ? default_world_path() : world_path);
        return factory(p, world);
      });
}

}  // namespace polibot::core
