// The terrain model file (onboard/proprio/models/*.pbtm) parser: bad magic, version, checksum,
// sizes, non-finite numbers must all be ModelError, never a crash or a huge allocation.
#include <vector>

#include "polibot/proprio/model.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::vector<uint8_t> bytes(data, data + size);
  try {
    const auto m = polibot::proprio::Model::parse(bytes, "fuzz.pbtm");
    m.validate();
    if (m.serialize().empty()) __builtin_trap();
  } catch (const polibot::proprio::ModelError&) {
  }
  return 0;
}
