// polibot-latency-probe: measures end-to-end latency of a running stack from outside, with one
// clock (this process's CLOCK_MONOTONIC) for both ends of each measurement:
//  * CAN frame in -> terrain class out: arrival of the last sensor frame of a window (the newest
//    frame stamped <= terrain_class_t.utime on the bus) to the arrival of that POLIBOT_TERRAIN;
//  * perceived patch in -> drive command out: arrival of a patch (a full POLIBOT_TERRAIN_PATCH or a
//    POLIBOT_TERRAIN_PATCH_DELTA, decoded as the planner does: a delta that does not apply starts
//    no measurement) to the arrival of the next MOTOR_CMD frame on the CAN bus.
// Prints p50 / p99 / max in ms and writes them as JSON.
//   polibot-latency-probe --duration S [--can URL] [--lcm URL] [--json FILE]
#include <poll.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <lcm/lcm-cpp.hpp>
#include <polibot/terrain_class_t.hpp>
#include <string>
#include <vector>

#include "polibot/can_bus/can_transport.hpp"
#include "polibot/core/clock.hpp"
#include "polibot/msgs/channels.hpp"
#include "polibot/msgs/terrain_patch.hpp"

namespace {
struct Probe {
  // Ring of (sim timestamp, arrival) of recent sensor frames.
  static constexpr int kRing = 4096;
  int64_t frame_ts[kRing] = {}, frame_arrival[kRing] = {};
  int head = 0, count = 0;
  std::vector<double> terrain_ms, command_ms;
  int64_t pending_patch_arrival = -1;
  polibot::msgs::TerrainPatchDecoder patches;  // both patch channels, as the planner reads them

  void on_frame(const polibot::can::CanFrame& f, int64_t arrival) {
    if (f.id == 0x100) {  // MOTOR_CMD
      if (pending_patch_arrival >= 0) {
        command_ms.push_back((arrival - pending_patch_arrival) / 1000.0);
        pending_patch_arrival = -1;
      }
      return;
    }
    frame_ts[head] = f.timestamp_us;
    frame_arrival[head] = arrival;
    head = (head + 1) % kRing;
    count = std::min(count + 1, kRing);
  }
  void on_terrain(int64_t window_end_utime, int64_t arrival) {
    int64_t best_ts = -1, best_arrival = -1;
    for (int i = 0; i < count; ++i) {
      const int k = (head - 1 - i + kRing) % kRing;
      if (frame_ts[k] <= window_end_utime && frame_ts[k] > best_ts) {
        best_ts = frame_ts[k];
        best_arrival = frame_arrival[k];
      }
    }
    if (best_arrival >= 0) terrain_ms.push_back((arrival - best_arrival) / 1000.0);
  }
};

double pct(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(p / 100.0 * v.size()))];
}

Probe* g_probe = nullptr;
}  // namespace

int main(int argc, char** argv) {
  double duration = 30;
  std::string can_url = polibot::can_bus::kDefaultBusUrl,
              lcm_url = "udpm://239.255.76.67:7667?ttl=0", json;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--duration")
      duration = std::atof(argv[i + 1]);
    else if (a == "--can")
      can_url = argv[i + 1];
    else if (a == "--lcm")
      lcm_url = argv[i + 1];
    else if (a == "--json")
      json = argv[i + 1];
  }
  Probe probe;
  g_probe = &probe;
  auto bus = polibot::can_bus::open_can_transport(can_url);
  lcm::LCM lcm(lcm_url);
  lcm_subscribe(
      lcm.getUnderlyingLCM(), polibot::msgs::kTerrain,
      [](const lcm_recv_buf_t* rb, const char*, void*) {
        polibot::terrain_class_t m{};
        if (m.decode(rb->data, 0, static_cast<int>(rb->data_size)) > 0)
          g_probe->on_terrain(m.utime, polibot::core::SystemClock::monotonic_us());
      },
      nullptr);
  for (const char* channel : {polibot::msgs::kTerrainPatch, polibot::msgs::kTerrainPatchDelta})
    lcm_subscribe(
        lcm.getUnderlyingLCM(), channel,
        [](const lcm_recv_buf_t* rb, const char* ch, void*) {
          const int64_t arrival = polibot::core::SystemClock::monotonic_us();
          if (g_probe->patches.decode_channel(ch, static_cast<const uint8_t*>(rb->data),
                                              static_cast<int>(rb->data_size)) &&
              g_probe->pending_patch_arrival < 0)
            g_probe->pending_patch_arrival = arrival;
        },
        nullptr);
  const int64_t end =
      polibot::core::SystemClock::monotonic_us() + static_cast<int64_t>(duration * 1e6);
  polibot::can::CanFrame frames[64];
  while (polibot::core::SystemClock::monotonic_us() < end) {
    pollfd fds[2] = {{lcm.getFileno(), POLLIN, 0}, {bus->poll_fd(), POLLIN, 0}};
    if (poll(fds, 2, 50) <= 0) continue;
    const int64_t now = polibot::core::SystemClock::monotonic_us();
    if (fds[1].revents & POLLIN) {
      const int n = bus->receive(frames, 64, 0);
      for (int i = 0; i < n; ++i) probe.on_frame(frames[i], now);
    }
    if (fds[0].revents & POLLIN) lcm_handle_timeout(lcm.getUnderlyingLCM(), 0);
  }
  char buf[512];
  std::snprintf(
      buf, sizeof buf,
      "{\"can_to_terrain_ms\": {\"n\": %zu, \"p50\": %.3f, \"p99\": %.3f, \"max\": %.3f},\n"
      " \"patch_to_command_ms\": {\"n\": %zu, \"p50\": %.3f, \"p99\": %.3f, \"max\": %.3f}}\n",
      probe.terrain_ms.size(), pct(probe.terrain_ms, 50), pct(probe.terrain_ms, 99),
      pct(probe.terrain_ms, 100), probe.command_ms.size(), pct(probe.command_ms, 50),
      pct(probe.command_ms, 99), pct(probe.command_ms, 100));
  std::printf("%s", buf);
  if (!json.empty()) std::ofstream(json) << buf;
  return probe.terrain_ms.empty() ? 1 : 0;
}
