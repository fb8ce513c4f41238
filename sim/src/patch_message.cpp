#include "patch_message.hpp"

#include <polibot/terrain_patch_t.hpp>

namespace polibot::sim {

struct PatchMessage {
  polibot::terrain_patch_t msg{};
};

PatchMessage* patch_create(int cells, double resolution_m) {
  auto* p = new PatchMessage();
  p->msg.rows = static_cast<int16_t>(cells);
  p->msg.cols = static_cast<int16_t>(cells);
  p->msg.resolution_m = resolution_m;
  for (auto& row : p->msg.height_m)
    for (float& h : row) h = patch_unknown_height();
  return p;
}
void patch_destroy(PatchMessage* p) { delete p; }
float* patch_row(PatchMessage* p, int row) { return p->msg.height_m[row]; }
float patch_unknown_height() {
  return static_cast<float>(polibot::terrain_patch_t::UNKNOWN_HEIGHT);
}
void patch_publish(PatchMessage* p, core::MessageSink* sink, int64_t utime, double origin_x,
                   double origin_y) {
  p->msg.utime = utime;
  p->msg.origin_m[0] = origin_x;
  p->msg.origin_m[1] = origin_y;
  sink->publish("POLIBOT_TERRAIN_PATCH", p->msg);
}

}  // namespace polibot::sim
