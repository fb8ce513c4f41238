// polibot-canplay: replays a candump -L log onto a CAN bus URL (udpbus for machines without
// AF_CAN, socketcan:vcan0 in the HIL VM) — the user-space counterpart of can-utils' canplayer.
//   polibot-canplay LOG [URL] [--realtime] [--loop]
// URL defaults to the default bus (udpbus:239.255.76.68:7668). Frames keep their logged
// timestamps (udpbus carries them). --realtime paces frames by the log's time differences;
// otherwise frames go out as fast as the bus takes them.
#include <time.h>

#include <cstdio>
#include <cstring>
#include <exception>
#include <string>

#include "polibot/can_bus/can_transport.hpp"

namespace pb = polibot::can_bus;

namespace {
void sleep_us(int64_t us) {
  if (us <= 0) return;
  timespec ts{static_cast<time_t>(us / 1000000), static_cast<long>((us % 1000000) * 1000)};
  while (nanosleep(&ts, &ts) != 0) {
  }
}
}  // namespace

int main(int argc, char** argv) {
  std::string log, url = pb::kDefaultBusUrl;
  bool realtime = false, loop = false;
  int positional = 0;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "-h" || a == "--help") {
      std::printf("usage: polibot-canplay LOG [URL] [--realtime] [--loop]\n");
      return 0;
    } else if (a == "--realtime") {
      realtime = true;
    } else if (a == "--loop") {
      loop = true;
    } else if (positional == 0) {
      log = a;
      ++positional;
    } else if (positional == 1) {
      url = a;
      ++positional;
    } else {
      std::fprintf(stderr, "polibot-canplay: unexpected argument '%s'\n", a.c_str());
      return 2;
    }
  }
  if (log.empty()) {
    std::fprintf(stderr, "usage: polibot-canplay LOG [URL] [--realtime] [--loop]\n");
    return 2;
  }
  try {
    auto bus = pb::open_can_transport(url);
    uint64_t sent = 0, failed = 0;
    do {
      auto in = pb::open_can_transport("candump:" + log);
      pb::CanFrame frames[64];
      int64_t previous_us = -1;
      int n;
      while ((n = in->receive(frames, 64, 0)) >= 0) {
        for (int i = 0; i < n; ++i) {
          if (realtime && previous_us >= 0) sleep_us(frames[i].timestamp_us - previous_us);
          previous_us = frames[i].timestamp_us;
          if (bus->send(frames[i])) {
            ++sent;
          } else {
            ++failed;
          }
        }
      }
      if (in->stats().rx_errors) {
        std::fprintf(stderr, "polibot-canplay: %llu malformed log lines skipped\n",
                     static_cast<unsigned long long>(in->stats().rx_errors));
      }
    } while (loop);
    std::fprintf(stderr, "polibot-canplay: %llu frames sent to %s, %llu failed\n",
                 static_cast<unsigned long long>(sent), url.c_str(),
                 static_cast<unsigned long long>(failed));
    return failed ? 1 : 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "polibot-canplay: %s\n", e.what());
    return 1;
  }
}
