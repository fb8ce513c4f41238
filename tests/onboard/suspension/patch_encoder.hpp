#pragma once
// Builds encoded terrain_patch_t messages for the node tests (with polibot_msgs' encoder).
#include <cstdint>
#include <functional>
#include <vector>

std::vector<uint8_t> encode_patch(double origin_x, double origin_y, double resolution, int rows,
                                  int cols, const std::function<float(double x, double y)>& height);
float patch_unknown_height();
