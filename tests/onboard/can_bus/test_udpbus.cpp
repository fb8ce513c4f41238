// The user-space bus (udpbus): between two transports in this process and between two processes,
// never echoing a transport's own frames, carrying the sender's timestamps; malformed datagrams
// and sequence gaps are counted; send/receive do not allocate. Runs inside a private network
// namespace (NETNS), so no datagram can leave the machine.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstring>
#include <string>

#include "polibot/can/polibot_codec.hpp"
#include "polibot/can_bus/can_transport.hpp"
#include "polibot/core/alloc_counter.hpp"

namespace pb = polibot::can_bus;
using polibot::can::CanFrame;

namespace {
// Each test uses its own port, so tests never see each other's traffic.
std::string url(int port) { return "udpbus:239.255.76.68:" + std::to_string(port); }

CanFrame frame(uint32_t id, uint8_t first_byte, int64_t t_us) {
  CanFrame f;
  f.id = id;
  f.dlc = 8;
  for (int i = 0; i < 8; ++i) f.data[i] = static_cast<uint8_t>(first_byte + i);
  f.timestamp_us = t_us;
  return f;
}

// Receives until `want` frames arrived or ~2 s passed.
int receive_n(pb::CanTransport& bus, CanFrame* out, int want) {
  int got = 0;
  for (int tries = 0; tries < 40 && got < want; ++tries) {
    const int n = bus.receive(out + got, want - got, 50);
    if (n > 0) got += n;
  }
  return got;
}
}  // namespace

TEST(UdpBus, TwoTransportsInOneProcessSeeEachOtherButNotThemselves) {
  auto a = pb::open_can_transport(url(17001));
  auto b = pb::open_can_transport(url(17001));
  ASSERT_TRUE(a->send(frame(0x140, 10, 1234567)));
  CanFrame got[4];
  ASSERT_EQ(receive_n(*b, got, 1), 1);
  EXPECT_EQ(got[0].id, 0x140u);
  EXPECT_EQ(got[0].dlc, 8);
  EXPECT_EQ(got[0].data[7], 17);
  EXPECT_EQ(got[0].timestamp_us, 1234567);  // the sender's timestamp travels with the frame
  EXPECT_EQ(a->receive(got, 4, 100), 0);    // no echo of its own frame
  ASSERT_TRUE(b->send(frame(0x100, 0, 42)));
  ASSERT_EQ(receive_n(*a, got, 1), 1);
  EXPECT_EQ(got[0].id, 0x100u);
  EXPECT_EQ(got[0].timestamp_us, 42);
  EXPECT_EQ(b->receive(got, 4, 100), 0);
  EXPECT_EQ(a->stats().tx, 1u);
  EXPECT_EQ(a->stats().rx, 1u);
  EXPECT_EQ(b->stats().rx, 1u);
  EXPECT_GE(a->poll_fd(), 0);
  EXPECT_STREQ(a->name(), url(17001).c_str());
}

// A send-only user (the planner's drive commands) keeps no queue of the bus's frames: nothing
// waits in its socket after others sent, its own frames still reach every receiver, and a
// receiver beside it still gets the others' frames.
TEST(UdpBus, SendOnlyTransportQueuesNothingAndStillSends) {
  auto receiver = pb::open_can_transport(url(17009));
  auto send_only = pb::open_can_transport(url(17009), pb::CanDirection::kSendOnly);
  auto other = pb::open_can_transport(url(17009));
  for (int i = 0; i < 500; ++i) {
    ASSERT_TRUE(other->send(frame(0x121, 2, i)));
    if (i % 50 == 49) usleep(2000);  // paced: the receivers' socket buffers are not under test
  }
  CanFrame all[512];
  EXPECT_EQ(receive_n(*receiver, all, 500), 500);
  int queued = -1;
  ASSERT_EQ(ioctl(send_only->poll_fd(), FIONREAD, &queued), 0);
  EXPECT_EQ(queued, 0);
  CanFrame got[4];
  EXPECT_EQ(send_only->receive(got, 4, 50), 0);
  EXPECT_EQ(send_only->stats().rx, 0u);
  ASSERT_TRUE(send_only->send(frame(0x130, 3, 77)));
  ASSERT_EQ(receive_n(*other, got, 1), 1);
  EXPECT_EQ(got[0].id, 0x130u);
  EXPECT_EQ(got[0].timestamp_us, 77);
  ASSERT_EQ(receive_n(*receiver, got, 1), 1);
  EXPECT_EQ(got[0].id, 0x130u);
}

TEST(UdpBus, ThreeTransportsAllSeeEveryOtherFlagsAndOrderKept) {
  auto a = pb::open_can_transport(url(17002));
  auto b = pb::open_can_transport(url(17002));
  auto c = pb::open_can_transport(url(17002));
  CanFrame ext = frame(0x1ABCDEF, 1, 5);
  ext.flags = CanFrame::kFlagExtended;
  CanFrame err = frame(0x004, 0, 6);
  err.flags = CanFrame::kFlagError;
  ASSERT_TRUE(a->send(ext));
  ASSERT_TRUE(a->send(err));
  for (int i = 0; i < 50; ++i) ASSERT_TRUE(a->send(frame(0x150, static_cast<uint8_t>(i), 100 + i)));
  for (auto* rx : {b.get(), c.get()}) {
    CanFrame got[64];
    ASSERT_EQ(receive_n(*rx, got, 52), 52);
    EXPECT_EQ(got[0].flags, CanFrame::kFlagExtended);
    EXPECT_EQ(got[0].id, 0x1ABCDEFu);
    EXPECT_EQ(got[1].flags, CanFrame::kFlagError);
    for (int i = 0; i < 50; ++i) EXPECT_EQ(got[2 + i].timestamp_us, 100 + i);
    EXPECT_EQ(rx->stats().error_frames, 1u);
    EXPECT_EQ(rx->stats().dropped, 0u);
  }
}

TEST(UdpBus, BetweenTwoProcesses) {
  const int port = 17003;
  int ready[2];
  ASSERT_EQ(pipe(ready), 0);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    // Echo node: answers every frame with id + 1 and the same payload, then exits.
    close(ready[0]);
    int rc = 1;
    try {
      auto bus = pb::open_can_transport(url(port));
      const char ok = 'r';
      if (write(ready[1], &ok, 1) != 1) _exit(3);
      int echoed = 0;
      for (int tries = 0; tries < 100 && echoed < 20; ++tries) {
        CanFrame in[8];
        const int n = bus->receive(in, 8, 50);
        for (int i = 0; i < n; ++i) {
          CanFrame out = in[i];
          out.id += 1;
          if (bus->send(out)) ++echoed;
        }
      }
      rc = echoed == 20 ? 0 : 2;
    } catch (...) {
      rc = 4;
    }
    _exit(rc);
  }
  close(ready[1]);
  auto bus = pb::open_can_transport(url(port));
  char c = 0;
  ASSERT_EQ(read(ready[0], &c, 1), 1);  // child's socket joined the group
  close(ready[0]);
  int received = 0;
  CanFrame got[32];
  for (int i = 0; i < 20; ++i) {
    ASSERT_TRUE(
        bus->send(frame(0x200 + 2 * static_cast<uint32_t>(i), static_cast<uint8_t>(i), 1000 * i)));
    const int n = receive_n(*bus, got, 1);
    ASSERT_EQ(n, 1) << "no echo for frame " << i;
    EXPECT_EQ(got[0].id, 0x201u + 2 * static_cast<uint32_t>(i));
    EXPECT_EQ(got[0].data[0], i);
    EXPECT_EQ(got[0].timestamp_us, 1000 * i);
    ++received;
  }
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
  EXPECT_EQ(received, 20);
}

namespace {
// Sends a hand-made datagram (as another, possibly broken, sender would).
void send_raw(int port, const uint8_t* bytes, size_t len) {
  const int fd = socket(AF_INET, SOCK_DGRAM, 0);
  ASSERT_GE(fd, 0);
  in_addr lo{};
  lo.s_addr = htonl(INADDR_LOOPBACK);
  setsockopt(fd, IPPROTO_IP, IP_MULTICAST_IF, &lo, sizeof lo);
  unsigned char ttl = 0;
  setsockopt(fd, IPPROTO_IP, IP_MULTICAST_TTL, &ttl, sizeof ttl);
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_port = htons(static_cast<uint16_t>(port));
  inet_pton(AF_INET, "239.255.76.68", &to.sin_addr);
  ASSERT_EQ(sendto(fd, bytes, len, 0, reinterpret_cast<sockaddr*>(&to), sizeof to),
            static_cast<ssize_t>(len));
  close(fd);
}
void datagram(uint8_t* d, uint64_t sender, uint32_t seq, uint32_t id) {
  std::memset(d, 0, 40);
  std::memcpy(d, "PCAN", 4);
  d[4] = 1;
  d[6] = 8;
  for (int i = 0; i < 8; ++i) d[8 + i] = static_cast<uint8_t>(sender >> (8 * i));
  for (int i = 0; i < 4; ++i) d[16 + i] = static_cast<uint8_t>(seq >> (8 * i));
  for (int i = 0; i < 4; ++i) d[20 + i] = static_cast<uint8_t>(id >> (8 * i));
}
}  // namespace

TEST(UdpBus, MalformedDatagramsAndSequenceGapsAreCounted) {
  const int port = 17004;
  auto bus = pb::open_can_transport(url(port));
  uint8_t d[40];
  datagram(d, 0xABCDEF, 0, 0x140);
  send_raw(port, d, 40);
  datagram(d, 0xABCDEF, 4, 0x140);  // seq 1..3 lost
  send_raw(port, d, 40);
  send_raw(port, d, 39);  // truncated
  datagram(d, 0xABCDEF, 5, 0x140);
  d[0] = 'X';  // wrong magic
  send_raw(port, d, 40);
  CanFrame got[8];
  EXPECT_EQ(receive_n(*bus, got, 2), 2);
  EXPECT_EQ(bus->receive(got, 8, 100), 0);
  const auto st = bus->stats();
  EXPECT_EQ(st.rx, 2u);
  EXPECT_EQ(st.dropped, 3u);
  EXPECT_EQ(st.rx_errors, 2u);
}

TEST(UdpBus, SendAndReceiveDoNotAllocate) {
  auto a = pb::open_can_transport(url(17005));
  auto b = pb::open_can_transport(url(17005));
  CanFrame got[16];
  polibot::core::AllocationScope scope;
  int received = 0;
  for (int i = 0; i < 200; ++i) {
    a->send(frame(0x141, static_cast<uint8_t>(i), i));
    pollfd p{b->poll_fd(), POLLIN, 0};
    poll(&p, 1, 100);
    const int n = b->receive(got, 16, 0);
    if (n > 0) received += n;
  }
  EXPECT_EQ(scope.allocations(), 0u);
  received += receive_n(*b, got, 200 - received > 16 ? 16 : 200 - received);
  EXPECT_EQ(received, 200);
}

TEST(UdpBus, ExplicitInterfaceAndTtlOptionsWork) {
  // The two-host form (ttl=1 on a named interface), here on loopback inside the test namespace.
  auto a = pb::open_can_transport(url(7681) + "?ttl=1&iface=127.0.0.1");
  auto b = pb::open_can_transport(url(7681) + "?iface=127.0.0.1");
  ASSERT_TRUE(a->send(frame(0x140, 3, 42)));
  CanFrame got[2];
  ASSERT_EQ(receive_n(*b, got, 1), 1);
  EXPECT_EQ(got[0].id, 0x140u);
  EXPECT_EQ(got[0].timestamp_us, 42);
}

TEST(UdpBus, BadOptionsAreClearErrors) {
  auto message = [](const std::string& u) {
    try {
      pb::open_can_transport(u);
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(message(url(7682) + "?ttl=300").find("ttl"), std::string::npos);
  EXPECT_NE(message(url(7682) + "?iface=not-an-ip").find("iface"), std::string::npos);
  EXPECT_NE(message(url(7682) + "?colour=red").find("unknown option"), std::string::npos);
}
