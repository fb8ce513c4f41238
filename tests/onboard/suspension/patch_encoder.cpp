#include "patch_encoder.hpp"

#include "polibot/msgs/terrain_patch.hpp"

std::vector<uint8_t> encode_patch(double ox, double oy, double res, int rows, int cols,
                                  const std::function<float(double, double)>& height) {
  std::vector<float> h(static_cast<size_t>(rows) * cols);
  for (int i = 0; i < rows; ++i)
    for (int j = 0; j < cols; ++j)
      h[static_cast<size_t>(i) * cols + j] = height(ox + j * res, oy + i * res);
  return polibot::msgs::encode_terrain_patch(1, ox, oy, res, rows, cols, h.data());
}

float patch_unknown_height() { return polibot::msgs::kUnknownHeight; }
