// The codec tables must match firmware/can/polibot.dbc (the source of truth): this test writes the
// C++ tables as JSON and tools/can/check_dbc_tables.py compares them with the DBC parsed by
// cantools (ids, names, senders, DLC, and every signal's start/length/byte
// order/sign/scale/offset/min/max/unit).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

#include "polibot/can/polibot_codec.hpp"

namespace pc = polibot::can;

TEST(CanDbc, CodecTablesMatchDbcParsedByCantools) {
  std::string tmpl = testing::TempDir() + "polibot_codec_tables_XXXXXX";
  char* path = tmpl.data();
  const int fd = mkstemp(path);
  ASSERT_GE(fd, 0);
  close(fd);
  {
    std::ofstream out(path);
    size_t n = 0;
    const pc::FrameSpec* frames = pc::frame_specs(&n);
    out.precision(17);
    out << "{\"frames\": [";
    for (size_t i = 0; i < n; ++i) {
      const pc::FrameSpec& f = frames[i];
      out << (i ? "," : "") << "\n {\"id\": " << f.id << ", \"name\": \"" << f.name
          << "\", \"sender\": \"" << f.sender << "\", \"dlc\": " << int(pc::kFrameDlc)
          << ", \"signals\": [";
      for (int s = 0; s < f.signal_count; ++s) {
        const pc::SignalSpec& g = f.signals[s];
        out << (s ? "," : "") << "\n  {\"name\": \"" << g.name
            << "\", \"start\": " << int(g.start_bit) << ", \"length\": " << int(g.length)
            << ", \"signed\": " << (g.is_signed ? "true" : "false") << ", \"scale\": " << g.scale
            << ", \"offset\": " << g.offset << ", \"min\": " << g.minimum
            << ", \"max\": " << g.maximum << ", \"unit\": \"" << g.unit << "\"}";
      }
      out << "]}";
    }
    out << "]}\n";
  }
  const std::string cmd = std::string(POLIBOT_PYTHON3) +
                          " " POLIBOT_SOURCE_DIR
                          "/tools/can/check_dbc_tables.py --dbc " POLIBOT_DBC_FILE " --tables " +
                          path;
  const int rc = std::system(cmd.c_str());
  std::remove(path);
  EXPECT_EQ(rc, 0) << cmd;
}

TEST(CanDbc, EveryFrameHasCounterAndChecksumLast) {
  size_t n = 0;
  const pc::FrameSpec* frames = pc::frame_specs(&n);
  EXPECT_EQ(n, 15u);
  for (size_t i = 0; i < n; ++i) {
    const pc::FrameSpec& f = frames[i];
    ASSERT_GE(f.signal_count, 3);
    EXPECT_STREQ(f.signals[f.signal_count - 2].name, "Counter") << f.name;
    EXPECT_EQ(f.signals[f.signal_count - 2].start_bit, pc::kCounterStartBit);
    EXPECT_STREQ(f.signals[f.signal_count - 1].name, "Checksum") << f.name;
    EXPECT_EQ(f.signals[f.signal_count - 1].start_bit, pc::kChecksumStartBit);
    EXPECT_EQ(pc::find_frame(f.id), &f);
  }
}
