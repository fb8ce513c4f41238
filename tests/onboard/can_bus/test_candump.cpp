// candump -L logs: format/parse round trip, writer -> "candump:" transport round trip, and
// compatibility with can-utils (log2long and log2asc read the files we write).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "polibot/can/polibot_codec.hpp"
#include "polibot/can_bus/can_transport.hpp"
#include "polibot/core/alloc_counter.hpp"

namespace pb = polibot::can_bus;
using polibot::can::CanFrame;

namespace {
std::string temp_path(const char* tag) {
  return testing::TempDir() + "polibot_" + tag + "_" + std::to_string(getpid()) + ".log";
}
CanFrame make(uint32_t id, uint8_t flags, std::vector<uint8_t> data, int64_t t_us) {
  CanFrame f;
  f.id = id;
  f.flags = flags;
  f.dlc = static_cast<uint8_t>(data.size());
  for (size_t i = 0; i < data.size(); ++i) f.data[i] = data[i];
  f.timestamp_us = t_us;
  return f;
}
// A mix of everything a log can hold: protocol frames, short DLC, extended, RTR, error frames.
std::vector<CanFrame> sample_frames() {
  std::vector<CanFrame> v;
  polibot::can::Encoder e;
  int64_t t = 1690000000123456;
  for (int i = 0; i < 20; ++i) {
    CanFrame f;
    EXPECT_TRUE(e.encode(polibot::can::LoadCell{i * 10.0, -i * 5.5, i * 0.25}, f));
    f.timestamp_us = t += 10000;
    v.push_back(f);
  }
  v.push_back(make(0x123, 0, {0xDE, 0xAD, 0xBE, 0xEF}, t += 1));
  v.push_back(make(0x7FF, 0, {}, t += 999999));
  v.push_back(make(0x12345678, CanFrame::kFlagExtended, {1, 2}, t += 5));
  v.push_back(make(0x100, CanFrame::kFlagRemote, {}, t += 5));
  v.push_back(make(0x004, CanFrame::kFlagError, {0, 0, 4, 0, 0, 0, 0, 0}, t += 5));
  return v;
}
void expect_same(const CanFrame& a, const CanFrame& b, const std::string& what) {
  EXPECT_EQ(a.id, b.id) << what;
  EXPECT_EQ(a.flags, b.flags) << what;
  EXPECT_EQ(a.dlc, b.dlc) << what;
  EXPECT_EQ(a.timestamp_us, b.timestamp_us) << what;
  if (!(a.flags & CanFrame::kFlagRemote)) {
    EXPECT_EQ(0, std::memcmp(a.data, b.data, a.dlc)) << what;
  }
}
std::string run(const std::string& cmd) {
  std::string out;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return out;
  char buf[512];
  while (std::fgets(buf, sizeof buf, p)) out += buf;
  const int rc = pclose(p);
  EXPECT_EQ(rc, 0) << cmd;
  return out;
}
bool have(const char* tool) {
  return std::system((std::string("command -v ") + tool + " >/dev/null").c_str()) == 0;
}
}  // namespace

TEST(Candump, ParsesTheCandumpLFormat) {
  CanFrame f;
  char iface[16];
  ASSERT_TRUE(
      pb::parse_candump_line("(1690000000.123456) vcan0 123#DEADBEEF\n", f, iface, sizeof iface));
  EXPECT_EQ(f.timestamp_us, 1690000000123456);
  EXPECT_STREQ(iface, "vcan0");
  EXPECT_EQ(f.id, 0x123u);
  EXPECT_EQ(f.flags, 0);
  EXPECT_EQ(f.dlc, 4);
  EXPECT_EQ(f.data[0], 0xDE);
  EXPECT_EQ(f.data[3], 0xEF);
  ASSERT_TRUE(pb::parse_candump_line("(1.5) can0 1FFFFFFF#01", f));  // short fraction, extended
  EXPECT_EQ(f.timestamp_us, 1500000);
  EXPECT_EQ(f.flags, CanFrame::kFlagExtended);
  EXPECT_EQ(f.id, 0x1FFFFFFFu);
  ASSERT_TRUE(pb::parse_candump_line("(0000000002.000001) vcan0 100#R8", f));
  EXPECT_EQ(f.flags, CanFrame::kFlagRemote);
  EXPECT_EQ(f.dlc, 8);
  ASSERT_TRUE(pb::parse_candump_line("(2.000001) vcan0 20000080#0000000000000000", f));
  EXPECT_EQ(f.flags, CanFrame::kFlagError);
  EXPECT_EQ(f.id, 0x80u);
  ASSERT_TRUE(
      pb::parse_candump_line("(2.000001) vcan0 123#11.22.33 R", f));  // separators, direction
  EXPECT_EQ(f.dlc, 3);
  EXPECT_EQ(f.data[2], 0x33);
}

TEST(Candump, RejectsMalformedLines) {
  CanFrame f;
  for (const char* bad :
       {"", "garbage", "(1.0) vcan0", "(1.0) vcan0 123", "(x.0) vcan0 123#00",
        "(1.0) vcan0 1234#00", "(1.0) vcan0 800#00", "(1.0) vcan0 123#0",
        "(1.0) vcan0 123#000102030405060708", "(1.0) vcan0 123##1DEAD", "(1.0) vcan0 123#ZZ"}) {
    EXPECT_FALSE(pb::parse_candump_line(bad, f)) << "'" << bad << "'";
  }
}

TEST(Candump, FormatParseRoundTrip) {
  for (const CanFrame& f : sample_frames()) {
    char line[128];
    const int n = pb::format_candump_line(f, "vcan0", line, sizeof line);
    ASSERT_GT(n, 0);
    CanFrame back;
    ASSERT_TRUE(pb::parse_candump_line(line, back)) << line;
    expect_same(f, back, line);
  }
}

TEST(Candump, WriterThenTransportReadsTheSameFrames) {
  const std::string path = temp_path("roundtrip");
  const std::vector<CanFrame> frames = sample_frames();
  {
    pb::CandumpLogWriter w(path, "vcan0");
    for (const CanFrame& f : frames) ASSERT_TRUE(w.write(f));
    EXPECT_EQ(w.frames_written(), frames.size());
  }
  auto bus = pb::open_can_transport("candump:" + path);
  std::vector<CanFrame> got;
  CanFrame buf[7];  // odd batch size: reads span calls
  int n;
  while ((n = bus->receive(buf, 7, 0)) >= 0) got.insert(got.end(), buf, buf + n);
  EXPECT_EQ(bus->receive(buf, 7, 0), -1);  // stays at end
  ASSERT_EQ(got.size(), frames.size());
  for (size_t i = 0; i < frames.size(); ++i)
    expect_same(frames[i], got[i], "frame " + std::to_string(i));
  const auto st = bus->stats();
  EXPECT_EQ(st.rx, frames.size());
  EXPECT_EQ(st.error_frames, 1u);
  EXPECT_EQ(st.rx_errors, 0u);
  EXPECT_FALSE(bus->send(frames[0]));  // a log is read-only
  EXPECT_EQ(bus->stats().tx_errors, 1u);
  std::remove(path.c_str());
}

TEST(Candump, TransportSkipsAndCountsBadLines) {
  const std::string path = temp_path("badlines");
  {
    std::ofstream out(path);
    out << "(1690000000.000001) vcan0 123#01\n"
        << "this is not a frame\n"
        << "\n"
        << "(1690000000.000002) vcan0 123##1DEAD\n"  // CAN FD: not ours
        << "(1690000000.000003) vcan0 124#02";       // last line without newline
  }
  auto bus = pb::open_can_transport("candump:" + path);
  CanFrame buf[8];
  ASSERT_EQ(bus->receive(buf, 8, 0), 2);
  EXPECT_EQ(buf[0].id, 0x123u);
  EXPECT_EQ(buf[1].id, 0x124u);
  EXPECT_EQ(buf[1].timestamp_us, 1690000000000003);
  EXPECT_EQ(bus->receive(buf, 8, 0), -1);
  EXPECT_EQ(bus->stats().rx_errors, 2u);
  std::remove(path.c_str());
}

TEST(Candump, WriterDoesNotAllocatePerFrame) {
  const std::string path = temp_path("alloc");
  pb::CandumpLogWriter w(path, "vcan0");
  const std::vector<CanFrame> frames = sample_frames();
  w.write(frames[0]);  // first write allocates the stdio buffer
  polibot::core::AllocationScope scope;
  for (int i = 0; i < 1000; ++i) w.write(frames[i % frames.size()]);
  EXPECT_EQ(scope.allocations(), 0u);
  std::remove(path.c_str());
}

// can-utils' log2long reads our log and prints every frame with the same id, DLC, bytes and time.
TEST(CandumpCanUtils, Log2longReadsOurLogs) {
  ASSERT_TRUE(have("log2long")) << "can-utils (log2long) missing: run tools/install_deps.sh";
  const std::string path = temp_path("log2long");
  const std::vector<CanFrame> frames = sample_frames();
  {
    pb::CandumpLogWriter w(path, "can0");
    for (const CanFrame& f : frames) w.write(f);
  }
  std::istringstream out(run("log2long < " + path));
  std::string line;
  size_t i = 0;
  for (; std::getline(out, line) && i < frames.size(); ++i) {
    const CanFrame& f = frames[i];
    // "(1690000000.133456)  can0       123   [4]  DE AD BE EF   '....'"
    long long sec = 0, usec = 0;
    char iface[16] = {}, idtext[16] = {};
    int dlc = -1, consumed = 0;
    ASSERT_EQ(std::sscanf(line.c_str(), "(%lld.%lld) %15s %15s [%d]%n", &sec, &usec, iface, idtext,
                          &dlc, &consumed),
              5)
        << line;
    EXPECT_EQ(sec * 1000000 + usec, f.timestamp_us) << line;
    EXPECT_STREQ(iface, "can0");
    uint32_t id = static_cast<uint32_t>(std::strtoul(idtext, nullptr, 16));
    if (f.flags & CanFrame::kFlagError) {
      EXPECT_EQ(id, f.id | 0x20000000u) << line;
      EXPECT_NE(line.find("ERRORFRAME"), std::string::npos) << line;
    } else {
      EXPECT_EQ(id, f.id) << line;
      EXPECT_EQ(std::strlen(idtext), (f.flags & CanFrame::kFlagExtended) ? 8u : 3u) << line;
    }
    if (f.flags & CanFrame::kFlagRemote) {
      EXPECT_NE(line.find("remote request"), std::string::npos) << line;
      continue;
    }
    EXPECT_EQ(dlc, f.dlc) << line;
    std::istringstream bytes(line.substr(consumed));
    for (int b = 0; b < f.dlc; ++b) {
      std::string hex;
      bytes >> hex;
      EXPECT_EQ(std::strtoul(hex.c_str(), nullptr, 16), f.data[b]) << line;
    }
  }
  EXPECT_EQ(i, frames.size());
  std::remove(path.c_str());
}

// can-utils' log2asc (Vector ASC converter) reads our log: relative times, ids, DLCs and bytes.
TEST(CandumpCanUtils, Log2ascReadsOurLogs) {
  ASSERT_TRUE(have("log2asc")) << "can-utils (log2asc) missing: run tools/install_deps.sh";
  const std::string path = temp_path("log2asc");
  const std::vector<CanFrame> frames = sample_frames();
  {
    pb::CandumpLogWriter w(path, "vcan0");
    for (const CanFrame& f : frames) w.write(f);
  }
  std::istringstream out(run("log2asc -I " + path + " vcan0"));
  std::string line;
  size_t i = 0;
  while (std::getline(out, line)) {
    double t = 0;
    int channel = 0;
    char idtext[24] = {};
    if (std::sscanf(line.c_str(), " %lf %d %23s", &t, &channel, idtext) != 3) continue;  // header
    ASSERT_LT(i, frames.size());
    const CanFrame& f = frames[i];
    EXPECT_EQ(channel, 1) << line;
    EXPECT_NEAR(t, (f.timestamp_us - frames[0].timestamp_us) * 1e-6, 0.5e-6) << line;
    if (f.flags & CanFrame::kFlagError) {
      EXPECT_STREQ(idtext, "ErrorFrame");
    } else {
      std::string id = idtext;
      EXPECT_EQ(id.back() == 'x', (f.flags & CanFrame::kFlagExtended) != 0) << line;
      EXPECT_EQ(std::strtoul(id.c_str(), nullptr, 16), f.id) << line;
      const std::string rx = (f.flags & CanFrame::kFlagRemote) ? "Rx   r " : "Rx   d ";
      const size_t pos = line.find(rx);
      ASSERT_NE(pos, std::string::npos) << line;
      std::istringstream rest(line.substr(pos + rx.size()));
      int dlc = -1;
      rest >> dlc;
      EXPECT_EQ(dlc, f.dlc) << line;
      if (!(f.flags & CanFrame::kFlagRemote)) {
        for (int b = 0; b < f.dlc; ++b) {
          std::string hex;
          rest >> hex;
          EXPECT_EQ(std::strtoul(hex.c_str(), nullptr, 16), f.data[b]) << line;
        }
      }
    }
    ++i;
  }
  EXPECT_EQ(i, frames.size());
  std::remove(path.c_str());
}

// Issue 16: a NUL byte inside a line made fgets-based reading skip the *next*, valid line.
TEST(Candump, NulByteInALineLosesOnlyThatLine) {
  const std::string path = temp_path("nul");
  {
    std::ofstream f(path, std::ios::binary);
    f << "(1690000000.000100) vcan0 100#0102030405060708\n";
    f << "(1690000000.000200) vcan0 1";
    f.put('\0');
    f << "0#0102\n";
    f << "(1690000000.000300) vcan0 110#1112131415161718\n";
    f << "(1690000000.0004";  // cut in the middle: the last record is half a line
  }
  auto t = pb::open_can_transport("candump:" + path);
  CanFrame frames[8];
  int total = 0, n;
  while ((n = t->receive(frames + total, 8 - total, 0)) > 0) total += n;
  ASSERT_EQ(total, 2);
  EXPECT_EQ(frames[0].id, 0x100u);
  EXPECT_EQ(frames[1].id, 0x110u);
  EXPECT_EQ(t->stats().rx_errors, 2u);  // the NUL line and the half line
  std::remove(path.c_str());
}
