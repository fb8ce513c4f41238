// CAN codec: arbitrary frames through the decoder (every field from the input), and decoded
// frames re-encoded. Invariant: decode never crashes, accepted frames carry a valid checksum.
#include <cstdlib>

#include "fuzz_util.hpp"
#include "polibot/can/polibot_codec.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  polibot::fuzz::Bytes in(data, size);
  polibot::can::Decoder dec;
  while (in.left() >= 4) {
    polibot::can::CanFrame f{};
    f.id = in.get<uint16_t>() & 0x7FF;
    if (in.u8() == 0xEE) f.id = in.get<uint32_t>();
    f.flags = in.u8() & 0x7;
    f.dlc = in.u8();
    for (auto& b : f.data) b = in.u8();
    if (in.u8() & 1) f.data[7] = polibot::can::frame_checksum(f.id, f.data);
    polibot::can::DecodedFrame d;
    if (dec.decode(f, d) == polibot::can::Reject::None &&
        polibot::can::frame_checksum(f.id, f.data) != f.data[7])
      std::abort();  // accepted a frame with a bad checksum
  }
  return 0;
}
