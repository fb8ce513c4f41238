// User-space CAN bus datagrams: the decoder the udpbus transport applies to every datagram.
#include "../../onboard/can_bus/src/transports.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  polibot::can::CanFrame f;
  uint64_t sender = 0;
  uint32_t seq = 0;
  if (polibot::can_bus::detail::decode_udpbus_datagram(data, size, f, &sender, &seq) &&
      (f.dlc > 8 || (!(f.flags & 0x5) && f.id > 0x7FF)))
    __builtin_trap();  // accepted something out of range
  return 0;
}
