#include "patch_encoder.hpp"

#include <memory>
#include <polibot/terrain_patch_t.hpp>

std::vector<uint8_t> encode_patch(double ox, double oy, double res, int rows, int cols,
                                  const std::function<float(double, double)>& height) {
  auto m = std::make_unique<polibot::terrain_patch_t>();
  m->utime = 1;
  m->origin_m[0] = ox;
  m->origin_m[1] = oy;
  m->resolution_m = res;
  m->rows = static_cast<int16_t>(rows);
  m->cols = static_cast<int16_t>(cols);
  for (int i = 0; i < 160; ++i)
    for (int j = 0; j < 160; ++j)
      m->height_m[i][j] = (i < rows && j < cols) ? height(ox + j * res, oy + i * res) : -9999.0f;
  std::vector<uint8_t> buf(m->getEncodedSize());
  m->encode(buf.data(), 0, static_cast<int>(buf.size()));
  return buf;
}

float patch_unknown_height() { return -9999.0f; }
