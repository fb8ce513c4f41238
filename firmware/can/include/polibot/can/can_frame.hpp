#pragma once
// One classic CAN 2.0 frame as every transport, codec and firmware node sees it. Plain data, no
// heap.
#include <cstdint>

namespace polibot::can {

struct CanFrame {
  static constexpr uint8_t kFlagExtended = 0x1;  // 29-bit identifier
  static constexpr uint8_t kFlagRemote = 0x2;    // RTR frame
  static constexpr uint8_t kFlagError = 0x4;     // error frame (SocketCAN CAN_ERR_FLAG)

  uint32_t id = 0;           // 11-bit (or 29-bit with kFlagExtended) identifier
  uint8_t dlc = 0;           // data length code, 0..8
  uint8_t flags = 0;         // kFlag* bits
  uint8_t data[8] = {};      // payload, only the first dlc bytes are meaningful
  int64_t timestamp_us = 0;  // receive (or send) time on the clock of whoever handles it, us
};

}  // namespace polibot::can
