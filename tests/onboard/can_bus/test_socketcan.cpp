// SocketCAN raw sockets: runs where AF_CAN exists (and vcan0 is up: the HIL VM), skips with the
// reason where it does not (this CI kernel has no AF_CAN).
#include <gtest/gtest.h>
#include <linux/can.h>
#include <net/if.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <string>

#include "polibot/can_bus/can_transport.hpp"

namespace pb = polibot::can_bus;
using polibot::can::CanFrame;

namespace {
// Empty when SocketCAN on vcan0 is usable, else the reason it is not.
std::string socketcan_unavailable() {
  const int fd = socket(PF_CAN, SOCK_RAW, CAN_RAW);
  if (fd < 0) {
    if (errno == EAFNOSUPPORT) {
      return "AF_CAN not available in this kernel (EAFNOSUPPORT); SocketCAN is exercised on vcan "
             "in the HIL test";
    }
    return std::string("socket(PF_CAN) failed: ") + std::strerror(errno);
  }
  close(fd);
  if (if_nametoindex("vcan0") == 0) {
    return "AF_CAN present but no vcan0 interface (ip link add dev vcan0 type vcan && ip link set "
           "up vcan0)";
  }
  return "";
}
CanFrame frame(uint32_t id, uint8_t b0) {
  CanFrame f;
  f.id = id;
  f.dlc = 8;
  f.data[0] = b0;
  return f;
}
int receive_n(pb::CanTransport& bus, CanFrame* out, int want) {
  int got = 0;
  for (int tries = 0; tries < 20 && got < want; ++tries) {
    const int n = bus.receive(out + got, want - got, 50);
    if (n > 0) got += n;
  }
  return got;
}
}  // namespace

TEST(SocketCan, OpenFailsWithAClearMessageWhereUnavailable) {
  const std::string why = socketcan_unavailable();
  if (why.empty()) GTEST_SKIP() << "SocketCAN is available here; this test covers the failure path";
  try {
    pb::open_can_transport("socketcan:vcan0");
    FAIL() << "expected std::runtime_error";
  } catch (const std::runtime_error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("socketcan:vcan0"), std::string::npos) << msg;
    EXPECT_TRUE(msg.find("EAFNOSUPPORT") != std::string::npos ||
                msg.find("vcan0") != std::string::npos)
        << msg;
  }
}

TEST(SocketCan, FramesTimestampsAndFiltersOnVcan0) {
  const std::string why = socketcan_unavailable();
  if (!why.empty()) GTEST_SKIP() << why;
  auto tx = pb::open_can_transport("socketcan:vcan0");
  auto rx = pb::open_can_transport("socketcan:vcan0");
  auto filtered = pb::open_can_transport("socketcan:vcan0?filter=0x110:0x7F0");
  ASSERT_TRUE(tx->send(frame(0x100, 1)));
  ASSERT_TRUE(tx->send(frame(0x111, 2)));
  CanFrame ext = frame(0x1234567, 3);
  ext.flags = CanFrame::kFlagExtended;
  ASSERT_TRUE(tx->send(ext));
  CanFrame got[8];
  ASSERT_EQ(receive_n(*rx, got, 3), 3);
  EXPECT_EQ(got[0].id, 0x100u);
  EXPECT_EQ(got[1].id, 0x111u);
  EXPECT_EQ(got[2].flags, CanFrame::kFlagExtended);
  EXPECT_EQ(got[2].id, 0x1234567u);
  EXPECT_GT(got[0].timestamp_us, 1000000000LL * 1000000LL);  // kernel wall-clock timestamp
  EXPECT_LE(got[0].timestamp_us, got[1].timestamp_us);
  EXPECT_EQ(tx->receive(got, 8, 50), 0);  // no echo of own frames (CAN_RAW_RECV_OWN_MSGS off)
  ASSERT_EQ(receive_n(*filtered, got, 1), 1);
  EXPECT_EQ(got[0].id, 0x111u);
  EXPECT_EQ(filtered->receive(got, 8, 100), 0);  // 0x100 and the extended frame filtered out
  EXPECT_EQ(rx->stats().rx, 3u);
  EXPECT_EQ(tx->stats().tx, 3u);
}

TEST(SocketCan, SendOnlyTransportReceivesNothingAndStillSends) {
  const std::string why = socketcan_unavailable();
  if (!why.empty()) GTEST_SKIP() << why;
  auto send_only = pb::open_can_transport("socketcan:vcan0", pb::CanDirection::kSendOnly);
  auto other = pb::open_can_transport("socketcan:vcan0");
  for (int i = 0; i < 50; ++i) ASSERT_TRUE(other->send(frame(0x121, static_cast<uint8_t>(i))));
  CanFrame got[8];
  EXPECT_EQ(send_only->receive(got, 8, 100), 0);
  EXPECT_EQ(send_only->stats().rx, 0u);
  ASSERT_TRUE(send_only->send(frame(0x130, 7)));
  ASSERT_EQ(receive_n(*other, got, 1), 1);
  EXPECT_EQ(got[0].id, 0x130u);
}

TEST(SocketCan, BadOptionsAreRejectedAtInit) {
  // Option parsing happens before the socket is opened, so this runs everywhere.
  EXPECT_THROW(pb::open_can_transport("socketcan:vcan0?filter=0x100"), std::runtime_error);
  EXPECT_THROW(pb::open_can_transport("socketcan:vcan0?filter=zz:0x7FF"), std::runtime_error);
  EXPECT_THROW(pb::open_can_transport("socketcan:vcan0?bitrate=500000"), std::runtime_error);
  EXPECT_THROW(pb::open_can_transport("socketcan:"), std::runtime_error);
}
