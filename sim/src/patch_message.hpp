#pragma once
// The perceived terrain patch message (terrain_patch_t, 100 kB), allocated once and filled in
// place; publishing does not allocate.
#include <cstdint>

#include "polibot/core/node.hpp"

namespace polibot::sim {

struct PatchMessage;
PatchMessage* patch_create(int cells, double resolution_m);  // all cells UNKNOWN_HEIGHT
void patch_destroy(PatchMessage* p);
float* patch_row(PatchMessage* p, int row);  // 160 floats
float patch_unknown_height();
void patch_publish(PatchMessage* p, core::MessageSink* sink, int64_t utime, double origin_x,
                   double origin_y);

}  // namespace polibot::sim
