// polibot-candecode: prints CAN frames decoded with physical units, validated by the codec.
//   polibot-candecode log.candump            (a `candump -L` log; same as candump:log.candump)
//   polibot-candecode udpbus:239.255.76.68:7668 [--count N]   (live bus; also socketcan:can0)
// Each line: time, id, frame name, counter, signals with units (value names for enumerations),
// or the rejection reason. A summary of accepted/rejected/lost frames goes to stderr at the end.
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <string>

#include "polibot/can/polibot_codec.hpp"
#include "polibot/can_bus/can_transport.hpp"

namespace pc = polibot::can;
namespace pb = polibot::can_bus;

namespace {
volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

const char* value_name(const char* signal, int64_t raw) {
  static const char* const kMode[] = {"Speed", "Stop"};
  static const char* const kState[] = {"Disabled", "Enabled", "Fault"};
  static const char* const kNodeState[] = {"Boot", "Operational", "Error"};
  if (std::strcmp(signal, "Mode") == 0 && raw >= 0 && raw <= 1) return kMode[raw];
  if (std::strcmp(signal, "State") == 0 && raw >= 0 && raw <= 2) return kState[raw];
  if (std::strcmp(signal, "NodeState") == 0 && raw >= 0 && raw <= 2) return kNodeState[raw];
  return nullptr;
}

void print_faults(uint64_t bits) {
  static const char* const kNames[] = {"overcurrent", "overtemperature", "undervoltage",
                                       "command_watchdog", "encoder"};
  std::printf("[");
  bool first = true;
  for (int b = 0; b < 8; ++b) {
    if (!(bits & (1u << b))) continue;
    std::printf("%s%s", first ? "" : ",", b < 5 ? kNames[b] : "reserved");
    first = false;
  }
  std::printf("]");
}

void print_frame(const pc::CanFrame& f, pc::Reject verdict) {
  std::printf("(%lld.%06lld) 0x%03X ", static_cast<long long>(f.timestamp_us / 1000000),
              static_cast<long long>(f.timestamp_us % 1000000), f.id);
  const pc::FrameSpec* spec = pc::find_frame(f.id);
  std::printf("%-18s ", spec ? spec->name : "?");
  if (verdict != pc::Reject::None) {
    std::printf("REJECTED %s\n", pc::reject_name(verdict));
    return;
  }
  std::printf("#%-2u", static_cast<unsigned>(
                           pc::extract_bits(f.data, pc::kCounterStartBit, pc::kCounterLength)));
  for (int i = 0; i < spec->signal_count - 2; ++i) {
    const pc::SignalSpec& s = spec->signals[i];
    uint64_t raw = pc::extract_bits(f.data, s.start_bit, s.length);
    int64_t value = static_cast<int64_t>(raw);
    if (s.is_signed && (raw >> (s.length - 1)) & 1)
      value = static_cast<int64_t>(raw | (~uint64_t{0} << s.length));
    const double phys = static_cast<double>(value) * s.scale + s.offset;
    std::printf(" %s=", s.name);
    if (std::strcmp(s.name, "Faults") == 0) {
      print_faults(raw);
    } else if (const char* name = value_name(s.name, value)) {
      std::printf("%s", name);
    } else if (s.scale == 1.0 && s.offset == 0.0) {
      std::printf("%lld", static_cast<long long>(value));
    } else {
      int decimals = 0;
      for (double sc = s.scale; sc < 0.999 && decimals < 6; sc *= 10) ++decimals;
      std::printf("%.*f", decimals, phys);
    }
    if (s.unit[0]) std::printf(" %s", s.unit);
  }
  std::printf("\n");
}
}  // namespace

int main(int argc, char** argv) {
  std::string source;
  long count = -1;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "-h" || a == "--help") {
      std::printf(
          "usage: polibot-candecode <candump-log | socketcan:IF | udpbus:GROUP:PORT | "
          "candump:FILE> "
          "[--count N]\nPrints Polibot CAN frames with physical units "
          "(firmware/can/polibot.dbc).\n");
      return 0;
    } else if (a == "--count" && i + 1 < argc) {
      char* end = nullptr;
      count = std::strtol(argv[++i], &end, 10);
      if (*argv[i] == '\0' || *end != '\0' || count < 0) {
        std::fprintf(stderr, "polibot-candecode: --count wants a whole number >= 0\n");
        return 2;
      }
    } else if (source.empty()) {
      source = a;
    } else {
      std::fprintf(stderr, "polibot-candecode: unexpected argument '%s'\n", a.c_str());
      return 2;
    }
  }
  if (source.empty()) {
    std::fprintf(stderr, "usage: polibot-candecode <candump-log | URL> [--count N] (--help)\n");
    return 2;
  }
  const bool is_url = source.rfind("socketcan:", 0) == 0 || source.rfind("udpbus:", 0) == 0 ||
                      source.rfind("candump:", 0) == 0;
  std::unique_ptr<pb::CanTransport> bus;
  try {
    bus = pb::open_can_transport(is_url ? source : "candump:" + source);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "polibot-candecode: %s\n", e.what());
    return 1;
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  pc::Decoder decoder;
  pc::CanFrame frames[64];
  long printed = 0;
  while (!g_stop && (count < 0 || printed < count)) {
    const int n = bus->receive(frames, 64, 200);
    if (n < 0) break;  // end of log
    for (int i = 0; i < n && (count < 0 || printed < count); ++i, ++printed) {
      pc::DecodedFrame d;
      print_frame(frames[i], decoder.decode(frames[i], d));
    }
  }
  std::fflush(stdout);
  const pb::CanTransport::Stats ts = bus->stats();
  std::fprintf(stderr,
               "polibot-candecode: %llu accepted, %llu rejected, %llu lost (counter gaps), %llu "
               "malformed lines/datagrams",
               static_cast<unsigned long long>(decoder.accepted()),
               static_cast<unsigned long long>(decoder.rejected_total()),
               static_cast<unsigned long long>(decoder.lost_frames()),
               static_cast<unsigned long long>(ts.rx_errors));
  for (size_t r = 1; r < pc::kRejectCount; ++r) {
    const uint64_t c = decoder.rejected(static_cast<pc::Reject>(r));
    if (c)
      std::fprintf(stderr, ", %s %llu", pc::reject_name(static_cast<pc::Reject>(r)),
                   static_cast<unsigned long long>(c));
  }
  std::fprintf(stderr, "\n");
  return 0;
}
