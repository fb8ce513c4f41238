#pragma once
// Seeded synthetic Mars-like DTM (library polibot_maps): fractal rolling terrain with a regional
// tilt, bowl craters with raised rims, rock fields, and a material layer (bedrock, gravel,
// regolith). The defaults are the embedded demo map: 200 m x 200 m at 0.25 m, start and goal
// 150-250 m apart, connected under the slope rule, with the straight segment between them blocked
// (so the route needs real planning). Same params (incl. seed) -> bit-identical map.
#include <cstdint>

#include "polibot/maps/dtm.hpp"

namespace polibot::maps {

struct MarsTerrainParams {
  uint64_t seed = 1;
  double size_m = 200.0;       // square map side, m
  double resolution_m = 0.25;  // m
  double relief_m = 3.0;       // amplitude of the rolling terrain, m
  double tilt_deg = 2.0;       // regional slope, deg
  int n_craters = 14;          // small/medium craters scattered over the map
  double crater_radius_min_m = 3.0;
  double crater_radius_max_m = 14.0;
  double blocking_crater_radius_m = 22.0;  // crater placed across the start-goal segment
  int n_rock_fields = 8;
  int rocks_per_field = 40;
  double rock_radius_min_m = 0.25;
  double rock_radius_max_m = 0.8;
  double sand_fraction = 0.25;  // share of the map that is regolith (roughly)
  double gravel_fraction = 0.30;
  double min_start_goal_m = 150.0;
  double max_start_goal_m = 250.0;
  double max_safe_slope_deg = 20.0;  // obstacle rule used to check feasibility (Eq. 3.47)
  int max_attempts = 40;             // layouts tried before giving up (throws)
};

struct MarsTerrain {
  Dtm dtm;                     // with the material layer filled
  double start_m[2] = {0, 0};  // map frame, m
  double goal_m[2] = {0, 0};
  double start_yaw_rad = 0.0;  // facing the goal
  int attempts = 0;            // layouts tried
};

// The map plus the start/goal it was made for. Throws std::runtime_error when no feasible layout
// is found within max_attempts.
MarsTerrain generate_mars_scenario(const MarsTerrainParams& params = {});
// Just the map (same as generate_mars_scenario(params).dtm).
Dtm generate_mars_terrain(const MarsTerrainParams& params = {});

}  // namespace polibot::maps
