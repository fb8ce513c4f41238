// polibot-fault-injector (test helper, issue 16): joins a running demo stack and injects faults at
// seeded random simulation times: a POLIBOT_CLOCK far in the future, NaN poses and a 1e20-yaw
// pose, a terrain patch with absurd values, terrain patch deltas that do not apply (one whose base
// patch was never held, one with a NaN height on the newest patch), bursts of corrupt CAN frames
// and malformed user-space
// bus datagrams, SIGKILL of one process (its pid from its POLIBOT_HEALTH), and a CAN node silent
// for a while. The silence is done by the simulator (polibot-sim --silence-can, the wiring fault
// of the simulated rover): `--print-silence` prints the window this seed gives, for the sim's
// command line, and exits; the running injector checks that no frame of that node was on the bus
// in the window. It then reports the victims' rejection counters and every health problem they
// reported, so the test can check every fault was seen and counted. Stops on SIGTERM/SIGINT (the
// launcher) and prints the report.
//   polibot-fault-injector --lcm URL --can URL --seed N --from S --to S [--kill NAME]
//                          [--print-silence]
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <lcm/lcm-cpp.hpp>
#include <map>
#include <memory>
#include <polibot/clock_t.hpp>
#include <polibot/health_t.hpp>
#include <polibot/pose_t.hpp>
#include <polibot/terrain_patch_delta_t.hpp>
#include <polibot/terrain_patch_t.hpp>
#include <random>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "polibot/can/polibot_codec.hpp"
#include "polibot/can_bus/can_transport.hpp"
#include "polibot/msgs/channels.hpp"
#include "polibot/msgs/terrain_patch.hpp"

namespace msgs = polibot::msgs;
using Decoder = polibot::msgs::TerrainPatchDecoder;

namespace {
volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

struct State {
  int64_t sim_us = 0;
  int64_t patch_utime = -1;  // utime of the newest terrain patch (full or delta) on the bus
  double patch_origin_m[2] = {0, 0};                // and its origin
  std::map<std::string, polibot::health_t> health;  // the last one per process
  // The largest value of each counter per process over every report (a restarted process starts
  // its counters at zero again).
  std::map<std::string, std::map<std::string, int64_t>> max_counter;
  // Every distinct DEGRADED/ERROR detail per process (at most 32 each).
  std::map<std::string, std::set<std::string>> problems;
};

// The silenced CAN node: the IMU node (accel, gyro, heartbeat), kSilenceS of sim time.
constexpr double kSilenceS = 8.0;
bool is_imu_frame(uint32_t id) {
  return id == polibot::can::kIdImuAccel || id == polibot::can::kIdImuGyro ||
         id == polibot::can::kIdHeartbeatBase + polibot::can::kNodeImu;
}

void on_clock(const lcm_recv_buf_t* rb, const char*, void* u) {
  polibot::clock_t c;
  if (c.decode(rb->data, 0, static_cast<int>(rb->data_size)) > 0 && c.utime < 1000000000000LL)
    static_cast<State*>(u)->sim_us = std::max(static_cast<State*>(u)->sim_us, c.utime);
}
// Big-endian 8 bytes.
uint64_t be64(const uint8_t* p) {
  uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v = (v << 8) | p[i];
  return v;
}
// Both patch types: 8-byte fingerprint, utime, then the origin (full patch) or base_utime and the
// origin (delta).
void on_patch(const lcm_recv_buf_t* rb, const char* channel, void* u) {
  const int at = std::strcmp(channel, msgs::kTerrainPatch) == 0 ? 16 : 24;
  if (rb->data_size < static_cast<uint32_t>(at + 16)) return;
  const uint8_t* d = static_cast<const uint8_t*>(rb->data);
  const int64_t t = static_cast<int64_t>(be64(d + 8));
  State* st = static_cast<State*>(u);
  if (t <= st->patch_utime) return;
  double origin[2];
  for (int i = 0; i < 2; ++i) {
    const uint64_t bits = be64(d + at + 8 * i);
    std::memcpy(&origin[i], &bits, sizeof(double));
  }
  // Only a patch the readers hold is "the newest": LCM loops the injector's own absurd patch back
  // to it, and the readers reject that one by its origin. Tracking it made the NaN delta a
  // lost-base one (rejected no_base, not height) whenever the bad deltas came within one patch
  // period after the absurd patch (CI, seed 238).
  if (!(std::fabs(origin[0]) <= Decoder::kMaxAbsOriginM) ||
      !(std::fabs(origin[1]) <= Decoder::kMaxAbsOriginM))
    return;
  st->patch_utime = t;
  st->patch_origin_m[0] = origin[0];
  st->patch_origin_m[1] = origin[1];
}
void on_health(const lcm_recv_buf_t* rb, const char*, void* u) {
  polibot::health_t h;
  try {  // lcm-gen's string decode throws on a length of 0
    if (h.decode(rb->data, 0, static_cast<int>(rb->data_size)) <= 0) return;
  } catch (const std::exception&) {
    return;
  }
  State* st = static_cast<State*>(u);
  auto& m = st->max_counter[h.process];
  for (int i = 0; i < h.n_counters; ++i)
    m[h.counter_names[i]] = std::max(m[h.counter_names[i]], h.counter_values[i]);
  auto& p = st->problems[h.process];
  if (h.state != polibot::health_t::STATE_OK && p.size() < 32) p.insert(h.detail);
  st->health[h.process] = h;
}

int64_t counter(const std::map<std::string, int64_t>& m, const std::string& name) {
  auto it = m.find(name);
  return it == m.end() ? -1 : it->second;
}

struct Options {
  std::string lcm_url = "udpm://239.255.76.67:7667?ttl=0", can_url = "udpbus:239.255.76.68:7668";
  std::string kill_name = "proprio";
  unsigned seed = 1;
  double from_s = 5, to_s = 30;
  bool print_silence = false;
};

// Returns false on an unknown argument.
bool parse_args(int argc, char** argv, Options& o) {
  std::vector<std::string> args(argv + 1, argv + argc);
  auto flag = std::find(args.begin(), args.end(), "--print-silence");
  if (flag != args.end()) {
    o.print_silence = true;
    args.erase(flag);
  }
  for (size_t i = 0; i + 1 < args.size(); i += 2) {
    const std::string &a = args[i], &v = args[i + 1];
    if (a == "--lcm")
      o.lcm_url = v;
    else if (a == "--can")
      o.can_url = v;
    else if (a == "--seed")
      o.seed = static_cast<unsigned>(std::stoul(v));
    else if (a == "--from")
      o.from_s = std::stod(v);
    else if (a == "--to")
      o.to_s = std::stod(v);
    else if (a == "--kill")
      o.kill_name = v;
    else {
      std::fprintf(stderr, "polibot-fault-injector: unknown argument %s\n", a.c_str());
      return false;
    }
  }
  return true;
}

enum Fault {
  kClockJump,
  kNanPose,
  kHugeYaw,
  kAbsurdPatch,
  kBadDelta,
  kCorruptCan,
  kSilence,
  kKill,
  kCount
};
const char* const kFaultNames[] = {"clock jump",   "NaN poses",  "1e20 yaw pose",
                                   "absurd patch", "bad deltas", "corrupt CAN burst",
                                   "imu silent",   "kill"};

// The seeded schedule (sim time, s) of every fault.
struct Schedule {
  double at[kCount];
  explicit Schedule(const Options& o) {
    std::mt19937_64 rng(o.seed);
    std::uniform_real_distribution<double> when(o.from_s, o.to_s);
    for (double& t : at) t = when(rng);
    // The kill comes last (after the silence ended), so the restarted victim's health shows the
    // counters of what came before only when it was the one that counted them (its counters
    // restart at zero).
    at[kSilence] = std::round(at[kSilence] * 1000) / 1000;  // as printed for the sim (ms)
    at[kKill] = std::max(*std::max_element(at, at + kKill), at[kSilence] + kSilenceS) + 2.0;
  }
};

class Injector {
 public:
  Injector(const Options& o, lcm::LCM& lcm)
      : o_(o), lcm_(lcm), schedule_(o), rng_(o.seed ^ 0x5eed), bus_(open_bus(o.can_url)) {
    lcm_subscribe(lcm.getUnderlyingLCM(), msgs::kClock, &on_clock, &st_);
    lcm_subscribe(lcm.getUnderlyingLCM(), msgs::kHealth, &on_health, &st_);
    lcm_subscribe(lcm.getUnderlyingLCM(), msgs::kTerrainPatch, &on_patch, &st_);
    lcm_subscribe(lcm.getUnderlyingLCM(), msgs::kTerrainPatchDelta, &on_patch, &st_);
    silence_from_us_ = std::llround(schedule_.at[kSilence] * 1e6);
    silence_until_us_ = std::llround((schedule_.at[kSilence] + kSilenceS) * 1e6);
  }
  void run() {
    print_schedule();
    while (!g_stop) {
      lcm_.handleTimeout(20);
      count_imu_frames();
      const double t = st_.sim_us * 1e-6;
      for (int f = 0; f < kCount; ++f) {
        if (done_[f] || t < schedule_.at[f] || st_.sim_us == 0) continue;
        done_[f] = true;
        std::printf("[inject] %.2f s: %s\n", t, kFaultNames[f]);
        std::fflush(stdout);
        inject(static_cast<Fault>(f), t);
      }
    }
  }
  void report() const;

 private:
  static std::unique_ptr<polibot::can_bus::CanTransport> open_bus(const std::string& url) {
    return polibot::can_bus::open_can_transport(url);
  }
  void print_schedule() const {
    std::printf("[inject] seed %u, faults between %.1f and %.1f s of sim time:", o_.seed, o_.from_s,
                o_.to_s);
    for (int f = 0; f < kCount; ++f) std::printf(" %s@%.1f", kFaultNames[f], schedule_.at[f]);
    std::printf("\n");
    std::fflush(stdout);
  }
  // The silence window on the bus: IMU frames stamped (sender time) before, inside and after it.
  void count_imu_frames() {
    polibot::can::CanFrame rx[64];
    for (int n; (n = bus_->receive(rx, 64, 0)) > 0;)
      for (int k = 0; k < n; ++k) {
        if (!is_imu_frame(rx[k].id)) continue;
        const int64_t ts = rx[k].timestamp_us;
        if (ts < silence_from_us_)
          ++imu_before_;
        else if (ts < silence_until_us_)
          ++imu_in_window_;
        else
          ++imu_after_;
      }
  }
  void pose(double x, double y, double yaw) {
    polibot::pose_t p{};
    p.utime = st_.sim_us;
    p.position_m[0] = x;
    p.position_m[1] = y;
    p.rpy_rad[2] = yaw;
    p.orientation[0] = 1;
    lcm_.publish(msgs::kPose, &p);
  }
  void inject(Fault f, double t);
  void bad_deltas(double t);
  void corrupt_can();
  void kill_victim(double t);

  const Options& o_;
  lcm::LCM& lcm_;
  Schedule schedule_;
  std::mt19937_64 rng_;
  std::unique_ptr<polibot::can_bus::CanTransport> bus_;
  State st_;
  bool done_[kCount] = {};
  int nan_bursts_ = 0, yaw_bursts_ = 0;
  int64_t silence_from_us_ = 0, silence_until_us_ = 0;
  int64_t imu_in_window_ = 0, imu_before_ = 0, imu_after_ = 0;
};

void Injector::inject(Fault f, double t) {
  switch (f) {
    case kClockJump: {
      polibot::clock_t c{};
      c.utime = st_.sim_us + 10000000000000LL;  // +1e13 us
      c.realtime_factor = 1;
      lcm_.publish(msgs::kClock, &c);
      break;
    }
    case kNanPose:
      // 5 now and 5 more in each of the next 3 s (a UDP datagram may be lost on a loaded host:
      // the planner must count what it received)
      for (int k = 0; k < 5; ++k) pose(std::nan(""), 1.0, 0.0);
      if (++nan_bursts_ < 4) {
        done_[f] = false;
        schedule_.at[f] = t + 1.0;
      }
      break;
    case kHugeYaw:
      // 3 now and 3 in each of the next 2 s, as the NaN poses: one lost datagram on a loaded host
      // (the kernel's UDP receive-buffer drops, printed below) must not hide the fault
      for (int k = 0; k < 3; ++k) pose(10.0, 10.0, 1e20);
      if (++yaw_bursts_ < 3) {
        done_[f] = false;
        schedule_.at[f] = t + 1.0;
      }
      break;
    case kAbsurdPatch: {
      auto p = std::make_unique<polibot::terrain_patch_t>();
      p->utime = st_.sim_us;
      p->origin_m[0] = 1e300;
      p->origin_m[1] = 0;
      p->resolution_m = 1e-300;
      p->rows = p->cols = 160;
      lcm_.publish(msgs::kTerrainPatch, p.get());
      break;
    }
    case kBadDelta:
      bad_deltas(t);
      break;
    case kCorruptCan:
      corrupt_can();
      break;
    case kSilence:
      break;  // done by the simulator (--silence-can, the window --print-silence gave)
    case kKill:
      kill_victim(t);
      break;
    default:
      break;
  }
}

// Two terrain patch deltas, each sent 3 times (a datagram may be lost on a loaded host), that no
// reader may apply: one on a base patch nobody holds (base_utime between patch times: a lost
// delta; rejected no_base), one on the newest patch with a NaN height (rejected height, or
// out_of_order when a newer patch got there first). Retried a second later until a patch was seen.
void Injector::bad_deltas(double t) {
  if (st_.patch_utime < 0) {
    done_[kBadDelta] = false;
    schedule_.at[kBadDelta] = t + 1;
    return;
  }
  auto d = std::make_unique<polibot::terrain_patch_delta_t>();
  d->resolution_m = 0.25;
  d->rows = d->cols = 160;
  d->n_runs = 1;
  d->n_values = 1;
  d->run_start = {0};
  d->run_length = {1};
  d->height_m = {0.0f};
  d->utime = st_.patch_utime + 10000000;
  d->base_utime = st_.patch_utime - 1;
  for (int k = 0; k < 3; ++k) lcm_.publish(msgs::kTerrainPatchDelta, d.get());
  d->utime = st_.patch_utime + 1;
  d->base_utime = st_.patch_utime;
  d->origin_m[0] = st_.patch_origin_m[0];  // no shift: only the height is wrong
  d->origin_m[1] = st_.patch_origin_m[1];
  d->height_m = {std::nanf("")};
  for (int k = 0; k < 3; ++k) lcm_.publish(msgs::kTerrainPatchDelta, d.get());
}

// 200 frames of random bytes (bad CRC or repeated counters) and 50 malformed datagrams straight
// onto the user-space bus.
void Injector::corrupt_can() {
  for (int k = 0; k < 200; ++k) {
    polibot::can::CanFrame fr{};
    fr.id = 0x110 + (k % 2);
    fr.dlc = 8;
    for (auto& b : fr.data) b = static_cast<uint8_t>(rng_());
    fr.timestamp_us = st_.sim_us;
    bus_->send(fr);
  }
  const std::string spec = o_.can_url.substr(o_.can_url.find(':') + 1);
  const std::string host = spec.substr(0, spec.rfind(':'));
  const int port = std::atoi(spec.substr(spec.rfind(':') + 1).c_str());
  const int fd = socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in g{};
  g.sin_family = AF_INET;
  g.sin_port = htons(static_cast<uint16_t>(port));
  inet_pton(AF_INET, host.c_str(), &g.sin_addr);
  in_addr lo{};
  lo.s_addr = htonl(INADDR_LOOPBACK);
  setsockopt(fd, IPPROTO_IP, IP_MULTICAST_IF, &lo, sizeof lo);
  const char junk[] = "not a CAN datagram";
  for (int k = 0; k < 50; ++k)
    sendto(fd, junk, sizeof junk, 0, reinterpret_cast<const sockaddr*>(&g), sizeof g);
  close(fd);
}

// SIGKILL of the victim (its pid from its POLIBOT_HEALTH); retried a second later until seen.
void Injector::kill_victim(double t) {
  auto it = st_.health.find(o_.kill_name);
  if (it == st_.health.end()) {
    done_[kKill] = false;
    schedule_.at[kKill] = t + 1;
    return;
  }
  std::printf("[inject] SIGKILL %s (pid %d)\n", o_.kill_name.c_str(), it->second.pid);
  kill(it->second.pid, SIGKILL);
}

// What the victims counted (the largest value of each counter over their reports), every health
// problem they reported, the IMU frames around the silence, how many faults were injected.
void Injector::report() const {
  for (const auto& [name, h] : st_.health) {
    std::printf("[inject] health %s: state %d '%s'", name.c_str(), h.state, h.detail.c_str());
    for (const char* c : {"pose_rejected_nonfinite", "pose_rejected_range", "clock_jumps_rejected",
                          "can_transport_rx_malformed", "can_rx_rejected_bad_checksum",
                          "can_silent_steps_imu", "patch_deltas_applied",
                          "patch_delta_rejected_no_base", "patch_delta_rejected_out_of_order",
                          "patch_delta_rejected_height", "patch_delta_rejected_shift"}) {
      const auto m = st_.max_counter.find(name);
      const int64_t v = m == st_.max_counter.end() ? -1 : counter(m->second, c);
      if (v >= 0) std::printf(" %s=%lld", c, static_cast<long long>(v));
    }
    std::printf("\n");
  }
  for (const auto& [name, set] : st_.problems)
    for (const auto& d : set) std::printf("[inject] problem %s: '%s'\n", name.c_str(), d.c_str());
  std::printf(
      "[inject] imu frames on the bus: %lld before %.1f s, %lld in the silence, %lld after\n",
      static_cast<long long>(imu_before_), schedule_.at[kSilence],
      static_cast<long long>(imu_in_window_), static_cast<long long>(imu_after_));
  int n_done = 0;
  for (bool d : done_) n_done += d;
  std::printf("[inject] %d of %d faults injected\n", n_done, static_cast<int>(kCount));
}
}  // namespace

int main(int argc, char** argv) {
  Options o;
  if (!parse_args(argc, argv, o)) return 2;
  if (o.print_silence) {
    const Schedule s(o);
    std::printf("imu:%.3f:%.3f\n", s.at[kSilence], kSilenceS);
    return 0;
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  lcm::LCM lcm(o.lcm_url);
  if (!lcm.good()) return 2;
  Injector injector(o, lcm);
  injector.run();
  injector.report();
  return 0;
}
