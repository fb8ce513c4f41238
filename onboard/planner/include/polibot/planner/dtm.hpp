#pragma once
// Transitional: the map types moved to the library polibot_maps (polibot/maps/dtm.hpp, namespace
// polibot::maps). This header only keeps tools/demo/demo_monitor.cpp (issue 16 works on it)
// building until it includes polibot/maps/dtm.hpp itself; then this file is deleted. Do not include
// it in new code.
#include "polibot/maps/dtm.hpp"

namespace polibot::planner {
using maps::Dtm;
using maps::load_dtm;
using maps::load_material_map;
}  // namespace polibot::planner
