#pragma once
// The small synthetic map the planner-node tests drive on (60 m at 0.25 m, start-goal 35-45 m,
// seed 3): one definition so the tests use the same map.
#include "polibot/core/world.hpp"
#include "polibot/maps/mars_terrain.hpp"

namespace polibot::planner::testing {

// The shipped world description with Mars gravity (the planner's sinkage cost on Mars).
inline core::World mars_world() {
  core::World w = core::load_world(core::default_world_path());
  w.gravity_m_s2 = 3.721;
  return w;
}

inline maps::MarsTerrainParams small_mars_params() {
  maps::MarsTerrainParams p;
  p.seed = 3;
  p.size_m = 60;
  p.min_start_goal_m = 35;
  p.max_start_goal_m = 45;
  p.blocking_crater_radius_m = 6;
  p.crater_radius_max_m = 5;
  p.n_craters = 4;
  p.n_rock_fields = 2;
  return p;
}

}  // namespace polibot::planner::testing
