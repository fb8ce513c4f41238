// Issue 16: the proprio node's health names each rejection reason of the CAN codec, not only a
// total of rejected frames.
#include <gtest/gtest.h>

#include <cstring>
#include <string>

#include "polibot/proprio/proprio_node.hpp"

using namespace polibot;

namespace {
int64_t counter(const core::Node& n, const std::string& name) {
  core::Counter c[64];
  const int k = n.counters(c, 64);
  for (int i = 0; i < k; ++i)
    if (name == c[i].name) return c[i].value;
  return -1;
}
}  // namespace

TEST(ProprioNodeRejects, EachReasonHasItsOwnCounter) {
  proprio::ProprioConfig cfg =
      proprio::load_proprio_params(POLIBOT_SOURCE_DIR "/onboard/proprio/params/proprio.yaml");
  cfg.model_path.clear();
  proprio::ProprioNode node(cfg, std::nullopt);
  can::CanFrame bad_crc{};
  bad_crc.id = 0x140;  // IMU_ACCEL with a zero CRC byte: checksum mismatch
  bad_crc.dlc = 8;
  can::CanFrame unknown{};
  unknown.id = 0x555;
  unknown.dlc = 8;
  can::CanFrame short_frame{};
  short_frame.id = 0x141;
  short_frame.dlc = 3;
  node.on_can(bad_crc);
  node.on_can(bad_crc);
  node.on_can(unknown);
  node.on_can(short_frame);
  EXPECT_EQ(counter(node, "can_rx_rejected"), 4);
  EXPECT_EQ(counter(node, "can_rx_rejected_bad_checksum"), 2);
  EXPECT_EQ(counter(node, "can_rx_rejected_unknown_id"), 1);
  EXPECT_EQ(counter(node, "can_rx_rejected_bad_dlc"), 1);
  EXPECT_EQ(counter(node, "can_rx_rejected_error_frame"), 0);
}
