// open_can_transport() validates URLs at init and throws std::runtime_error naming the problem.
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "polibot/can_bus/can_transport.hpp"

namespace pb = polibot::can_bus;

namespace {
std::string error_of(const std::string& url) {
  try {
    pb::open_can_transport(url);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(TransportUrls, UnknownSchemeNamesTheChoices) {
  const std::string msg = error_of("serial:/dev/ttyUSB0");
  EXPECT_NE(msg.find("unknown scheme 'serial'"), std::string::npos) << msg;
  EXPECT_NE(error_of("vcan0").find("expected socketcan:"), std::string::npos);
}

TEST(TransportUrls, UdpBusValidatesAddressAndPort) {
  EXPECT_NE(error_of("udpbus:239.255.76.68:0").find("bad port"), std::string::npos);
  EXPECT_NE(error_of("udpbus:239.255.76.68:abc").find("bad port"), std::string::npos);
  EXPECT_NE(error_of("udpbus:10.0.0.1:7668").find("not a multicast group"), std::string::npos);
  EXPECT_NE(error_of("udpbus:nonsense:7668").find("bad IPv4 address"), std::string::npos);
  EXPECT_NE(error_of("udpbus:239.255.76.68").find("expected udpbus:"), std::string::npos);
}

TEST(TransportUrls, CandumpMissingFileNamesTheFile) {
  const std::string msg = error_of("candump:/nonexistent/dir/x.log");
  EXPECT_NE(msg.find("/nonexistent/dir/x.log"), std::string::npos) << msg;
  EXPECT_NE(msg.find("ENOENT"), std::string::npos) << msg;
}

TEST(TransportUrls, DefaultBusUrlIsTheUdpBus) {
  EXPECT_STREQ(pb::kDefaultBusUrl, "udpbus:239.255.76.68:7668");
}

TEST(TransportUrls, LogWriterRejectsBadInterfaceAndPath) {
  EXPECT_THROW(pb::CandumpLogWriter(testing::TempDir() + "polibot_x.log", "bad name"),
               std::runtime_error);
  EXPECT_THROW(pb::CandumpLogWriter("/nonexistent/dir/x.log", "vcan0"), std::runtime_error);
}
