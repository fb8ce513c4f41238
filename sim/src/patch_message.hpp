#pragma once
// terrain_patch_t lives in its own translation unit: lcm-gen 1.3.1 renders its `const float`
// member as an in-class initialiser C++17 rejects, so only patch_message.cpp includes it (built
// with -fpermissive, like the planner's decoder). Allocated once; publishing does not allocate.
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
