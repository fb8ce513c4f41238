#include "patch_encoder.hpp"

#include <memory>
#include <polibot/terrain_patch_t.hpp>

namespace polibot::plan_tool {

std::vector<uint8_t> encode_terrain_patch(int64_t utime, double ox, double oy, double res, int rows,
                                          int cols, const std::vector<float>& h) {
  auto m = std::make_unique<terrain_patch_t>();
  m->utime = utime;
  m->origin_m[0] = ox;
  m->origin_m[1] = oy;
  m->resolution_m = res;
  m->rows = static_cast<int16_t>(rows);
  m->cols = static_cast<int16_t>(cols);
  for (int r = 0; r < 160; ++r)
    for (int c = 0; c < 160; ++c)
      m->height_m[r][c] = (r < rows && c < cols) ? h[r * cols + c] : -9999.0f;
  std::vector<uint8_t> buf(m->getEncodedSize());
  m->encode(buf.data(), 0, static_cast<int>(buf.size()));
  return buf;
}

}  // namespace polibot::plan_tool
