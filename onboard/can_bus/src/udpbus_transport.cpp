// "udpbus:" — a user-space CAN bus for machines without AF_CAN (CI, laptops): every frame is one
// UDP datagram to a multicast group on the loopback interface, TTL 0 (never routed off the host),
// IP_MULTICAST_LOOP on so every socket on the host, in any process, receives it. Each transport
// has a random 64-bit sender id and drops its own datagrams, so it behaves like a CAN controller
// (no echo of its own frames). A per-sender sequence number detects datagrams lost in the kernel
// (socket buffer overflow) and counts them as dropped.
//
// Datagram (40 bytes, little-endian): "PCAN" | version 1 | flags | dlc | 0 | sender_id u64 |
// seq u32 | can id u32 | timestamp_us i64 | data[8].
#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/random.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <stdexcept>

#include "transports.hpp"

namespace polibot::can_bus {
namespace {

constexpr size_t kDatagramBytes = 40;
constexpr uint8_t kVersion = 1;

void put_u32(uint8_t* p, uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<uint8_t>(v >> (8 * i));
}
void put_u64(uint8_t* p, uint64_t v) {
  for (int i = 0; i < 8; ++i) p[i] = static_cast<uint8_t>(v >> (8 * i));
}
uint32_t get_u32(const uint8_t* p) {
  uint32_t v = 0;
  for (int i = 3; i >= 0; --i) v = (v << 8) | p[i];
  return v;
}
uint64_t get_u64(const uint8_t* p) {
  uint64_t v = 0;
  for (int i = 7; i >= 0; --i) v = (v << 8) | p[i];
  return v;
}

uint64_t make_sender_id() {
  static std::atomic<uint64_t> instance{0};
  uint64_t r = 0;
  if (getrandom(&r, sizeof r, GRND_NONBLOCK) != static_cast<ssize_t>(sizeof r)) r = 0;
  // pid + instance keep ids unique even without entropy.
  return r ^ (static_cast<uint64_t>(getpid()) << 32) ^ (instance.fetch_add(1) + 1);
}

class UdpBusTransport final : public detail::SocketTransport {
 public:
  UdpBusTransport(const std::string& url, const std::string& spec, CanDirection direction)
      : SocketTransport(url), sender_id_(make_sender_id()) {
    const Options o = parse_spec(spec);
    std::memset(&group_, 0, sizeof group_);
    group_.sin_family = AF_INET;
    group_.sin_port = htons(static_cast<uint16_t>(o.port));
    if (inet_pton(AF_INET, o.host.c_str(), &group_.sin_addr) != 1)
      fail("bad IPv4 address '" + o.host + "'");
    if (!IN_MULTICAST(ntohl(group_.sin_addr.s_addr)))
      fail("'" + o.host + "' is not a multicast group");
    if (direction == CanDirection::kSendOnly) {
      open_send_only_socket(o);
    } else {
      open_socket();
      join_group(o);
    }
  }
  bool send(const CanFrame& f) override {
    uint8_t d[kDatagramBytes] = {
        'P', 'C', 'A', 'N', kVersion, f.flags, f.dlc > 8 ? uint8_t{8} : f.dlc, 0};
    put_u64(d + 8, sender_id_);
    put_u32(d + 16, seq_);
    put_u32(d + 20, f.id);
    put_u64(d + 24, static_cast<uint64_t>(f.timestamp_us));
    std::memcpy(d + 32, f.data, 8);
    const ssize_t n = sendto(fd_, d, sizeof d, MSG_DONTWAIT,
                             reinterpret_cast<const sockaddr*>(&group_), sizeof group_);
    if (n != static_cast<ssize_t>(sizeof d)) {
      ++stats_.tx_errors;
      return false;
    }
    ++seq_;
    ++stats_.tx;
    return true;
  }

  int receive(CanFrame* out, int max_frames, int timeout_ms) override {
    int n = 0;
    bool waited = false;
    while (n < max_frames) {
      uint8_t d[kDatagramBytes + 1];
      const ssize_t r = recv(fd_, d, sizeof d, MSG_DONTWAIT);
      if (r < 0) {
        if (retry_after_empty_receive(n, &waited, timeout_ms)) continue;
        break;
      }
      uint64_t sender = 0;
      uint32_t seq = 0;
      if (!detail::decode_udpbus_datagram(d, static_cast<size_t>(r), out[n], &sender, &seq)) {
        ++stats_.rx_errors;  // malformed: counted (reported on the health channel by the runner)
        continue;
      }
      if (sender == sender_id_) continue;  // our own frame, looped back
      note_sequence(sender, seq);
      CanFrame& f = out[n++];
      ++stats_.rx;
      if (f.flags & CanFrame::kFlagError) ++stats_.error_frames;
    }
    return n;
  }

 private:
  // "<group>:<port>[?ttl=N&iface=A.B.C.D]" (empty: the default group and port).
  struct Options {
    std::string host = "239.255.76.68";
    int port = 7668;
    // Optional "?ttl=N&iface=A.B.C.D": a bus spanning computers (e.g. the two-host test over a
    // veth pair, or a laptop joined to a bench setup): join the group on that interface and let
    // datagrams cross one hop. Default: loopback, TTL 0 (never leaves the host).
    int ttl = 0;
    in_addr iface{htonl(INADDR_LOOPBACK)};
    bool explicit_iface = false;
  };

  Options parse_spec(const std::string& spec) {
    Options o;
    std::string spec_main = spec;
    const size_t q = spec.find('?');
    if (q != std::string::npos) {
      spec_main = spec.substr(0, q);
      parse_query(spec.substr(q + 1), o);
    }
    if (spec_main.empty()) return o;
    const size_t colon = spec_main.rfind(':');
    if (colon == std::string::npos) fail("expected udpbus:<multicast group>:<port>");
    o.host = spec_main.substr(0, colon);
    const std::string port_text = spec_main.substr(colon + 1);
    char* end = nullptr;
    const long p = std::strtol(port_text.c_str(), &end, 10);
    if (port_text.empty() || *end != '\0' || p < 1 || p > 65535)
      fail("bad port '" + port_text + "'");
    o.port = static_cast<int>(p);
    return o;
  }

  void parse_query(std::string rest, Options& o) {
    while (!rest.empty()) {
      const size_t amp = rest.find('&');
      const std::string kv = rest.substr(0, amp);
      rest = amp == std::string::npos ? "" : rest.substr(amp + 1);
      const size_t eq = kv.find('=');
      const std::string key = kv.substr(0, eq),
                        value = eq == std::string::npos ? "" : kv.substr(eq + 1);
      if (key == "ttl") {
        char* end = nullptr;
        const long t = std::strtol(value.c_str(), &end, 10);
        if (value.empty() || *end != '\0' || t < 0 || t > 255) fail("bad ttl '" + value + "'");
        o.ttl = static_cast<int>(t);
      } else if (key == "iface") {
        if (inet_pton(AF_INET, value.c_str(), &o.iface) != 1)
          fail("bad iface address '" + value + "'");
        o.explicit_iface = true;
      } else {
        fail("unknown option '" + key + "' (known: ttl, iface)");
      }
    }
  }

  // A non-blocking UDP socket bound to the group address: only datagrams to this group and port
  // reach us.
  void open_socket() {
    fd_ = socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
    if (fd_ < 0) fail_errno("socket(AF_INET, SOCK_DGRAM)");
    const int one = 1;
    if (setsockopt(fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one) < 0) fail_errno("SO_REUSEADDR");
    if (setsockopt(fd_, SOL_SOCKET, SO_REUSEPORT, &one, sizeof one) < 0) fail_errno("SO_REUSEPORT");
    const int rcvbuf = 1 << 20;  // ~26k datagrams: seconds of a 100 Hz rover bus
    setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &rcvbuf, sizeof rcvbuf);  // best effort
    if (bind(fd_, reinterpret_cast<const sockaddr*>(&group_), sizeof group_) < 0)
      fail_errno("bind");
  }

  // Membership of the group on the interface, TTL, loopback of our datagrams to other sockets.
  void join_group(const Options& o) {
    ip_mreq mreq{};
    mreq.imr_multiaddr = group_.sin_addr;
    in_addr loopback = o.iface;
    mreq.imr_interface = loopback;
    if (setsockopt(fd_, IPPROTO_IP, IP_ADD_MEMBERSHIP, &mreq, sizeof mreq) < 0) {
      if (o.explicit_iface) fail_errno("IP_ADD_MEMBERSHIP on the given iface");
      // Loopback without the MULTICAST flag (default namespace on some hosts): let the kernel
      // pick the interface; TTL 0 still keeps every datagram on this host.
      mreq.imr_interface.s_addr = htonl(INADDR_ANY);
      if (setsockopt(fd_, IPPROTO_IP, IP_ADD_MEMBERSHIP, &mreq, sizeof mreq) < 0) {
        fail_errno("IP_ADD_MEMBERSHIP");
      }
    } else {
      if (setsockopt(fd_, IPPROTO_IP, IP_MULTICAST_IF, &loopback, sizeof loopback) < 0) {
        fail_errno("IP_MULTICAST_IF");
      }
    }
    set_sending(o);
#ifdef IP_MULTICAST_ALL
    const int zero = 0;
    setsockopt(fd_, IPPROTO_IP, IP_MULTICAST_ALL, &zero, sizeof zero);
#endif
  }

  // A socket that only sends: never bound to the group's port and never a member, so the bus's
  // frames are never queued for it (leaving the group instead, IP_DROP_MEMBERSHIP, made the
  // kernel deliver the group to one of the remaining members only on a veth: the two-host test).
  void open_send_only_socket(const Options& o) {
    fd_ = socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
    if (fd_ < 0) fail_errno("socket(AF_INET, SOCK_DGRAM)");
    // Out of the interface the members joined on: the given one, or loopback where join_group
    // joins there (the kernel's route otherwise, as join_group's fallback).
    if ((o.explicit_iface || joins_on(o.iface)) &&
        setsockopt(fd_, IPPROTO_IP, IP_MULTICAST_IF, &o.iface, sizeof o.iface) < 0)
      fail_errno("IP_MULTICAST_IF");
    set_sending(o);
  }

  // Whether join_group joins on `iface` (else it falls back to the kernel's route for the group):
  // a throwaway socket tries the same membership. The loopback interface of the default network
  // namespace takes it on some hosts and refuses it on others, and a sender must leave by the
  // interface the members joined on (sent by the route instead, nothing arrived: make demo).
  bool joins_on(const in_addr& iface) const {
    const int fd = socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    if (fd < 0) return false;
    ip_mreq mreq{};
    mreq.imr_multiaddr = group_.sin_addr;
    mreq.imr_interface = iface;
    const bool ok = setsockopt(fd, IPPROTO_IP, IP_ADD_MEMBERSHIP, &mreq, sizeof mreq) == 0;
    close(fd);
    return ok;
  }

  // TTL and loopback of our datagrams to the other sockets of this host.
  void set_sending(const Options& o) {
    const unsigned char ttl = static_cast<unsigned char>(o.ttl);
    if (setsockopt(fd_, IPPROTO_IP, IP_MULTICAST_TTL, &ttl, sizeof ttl) < 0)
      fail_errno("IP_MULTICAST_TTL");
    const unsigned char loop = 1;
    if (setsockopt(fd_, IPPROTO_IP, IP_MULTICAST_LOOP, &loop, sizeof loop) < 0)
      fail_errno("IP_MULTICAST_LOOP");
  }

  // Fixed table of the senders seen recently; a sequence gap means datagrams were lost.
  void note_sequence(uint64_t sender, uint32_t seq) {
    int slot = -1, oldest = 0;
    for (int i = 0; i < kSenders; ++i) {
      if (senders_[i].used && senders_[i].id == sender) {
        slot = i;
        break;
      }
      if (senders_[i].last_use < senders_[oldest].last_use) oldest = i;
    }
    ++use_clock_;
    if (slot < 0) {
      senders_[oldest] = Sender{true, sender, seq, use_clock_};
      return;
    }
    Sender& s = senders_[slot];
    const uint32_t gap = seq - s.next_seq_expected();
    if (gap != 0 && gap < 0x80000000u) stats_.dropped += gap;
    s.last_seq = seq;
    s.last_use = use_clock_;
  }

  struct Sender {
    bool used = false;
    uint64_t id = 0;
    uint32_t last_seq = 0;
    uint64_t last_use = 0;
    uint32_t next_seq_expected() const { return last_seq + 1; }
  };
  static constexpr int kSenders = 32;

  uint64_t sender_id_;
  sockaddr_in group_{};
  uint32_t seq_ = 0;
  Sender senders_[kSenders];
  uint64_t use_clock_ = 0;
};

}  // namespace

namespace detail {
bool decode_udpbus_datagram(const uint8_t* d, size_t size, CanFrame& out, uint64_t* sender,
                            uint32_t* seq) {
  constexpr uint8_t kKnownFlags =
      CanFrame::kFlagExtended | CanFrame::kFlagRemote | CanFrame::kFlagError;
  if (size != kDatagramBytes || std::memcmp(d, "PCAN", 4) != 0 || d[4] != kVersion ||
      (d[5] & ~kKnownFlags) != 0 || d[6] > 8)
    return false;
  const uint32_t id = get_u32(d + 20);
  const bool wide = (d[5] & (CanFrame::kFlagExtended | CanFrame::kFlagError)) != 0;
  if (id > (wide ? 0x1FFFFFFFu : 0x7FFu)) return false;
  *sender = get_u64(d + 8);
  *seq = get_u32(d + 16);
  out.flags = d[5];
  out.dlc = d[6];
  out.id = id;
  out.timestamp_us = static_cast<int64_t>(get_u64(d + 24));
  std::memcpy(out.data, d + 32, 8);
  return true;
}

std::unique_ptr<CanTransport> open_udpbus(const std::string& url, const std::string& spec,
                                          CanDirection direction) {
  return std::make_unique<UdpBusTransport>(url, spec, direction);
}
}  // namespace detail

}  // namespace polibot::can_bus
