#pragma once
// MovingAI benchmark formats (https://movingai.com/benchmarks/formats.html), library polibot_maps.
// These keep their own convention: x = column, y = row counted from the TOP line of the file,
// cell (x, y) covers [x, x+1) x [y, y+1) in cell units. to_planner_grid() converts to the planner
// convention (row 0 = lowest y) and from_movingai_point()/to_movingai_point() convert points.
//
// Errors: throw std::runtime_error naming the file and the line (bad header values, sizes over
// the limits below, map lines of the wrong length, .scen entries outside their map).
#include <cstdint>
#include <string>
#include <vector>

namespace polibot::maps {

// Limits checked from the header before anything is allocated (the largest maps of the MovingAI
// benchmark sets are ~1.5k x 1.5k); map lines must be exactly `width` characters.
constexpr int kMaxMovingAiSide = 8192;
constexpr int64_t kMaxMovingAiCells = int64_t{4096} * 4096;
constexpr int kMaxMovingAiScenarios = 1000000;

struct MovingAiMap {
  int width = 0;                 // columns
  int height = 0;                // rows
  std::vector<uint8_t> blocked;  // height*width, row-major, row 0 = top line of the file
  bool is_blocked(int x, int y) const { return blocked[static_cast<size_t>(y) * width + x] != 0; }
};

struct MovingAiScenario {
  int bucket = 0;
  std::string map_name;
  int map_width = 0, map_height = 0;
  int start_x = 0, start_y = 0, goal_x = 0, goal_y = 0;
  double optimal_length = 0.0;  // octile length given by the file (cells)
};

// '.', 'G', 'S' are passable; '@', 'O', 'T', 'W' and anything else are blocked.
MovingAiMap load_movingai_map(const std::string& path);
void save_movingai_map(const MovingAiMap& map, const std::string& path);
std::vector<MovingAiScenario> load_movingai_scen(const std::string& path);

// Planner-convention occupancy (row 0 = lowest y): obstacle[r*width + c].
std::vector<uint8_t> to_planner_grid(const MovingAiMap& map);
// Continuous points: MovingAI (x, y-down, cell units) <-> planner map metres with cell size res.
inline void from_movingai_point(const MovingAiMap& m, double x, double y, double res, double* mx,
                                double* my) {
  *mx = x * res;
  *my = (m.height - y) * res;
}
inline void to_movingai_point(const MovingAiMap& m, double mx, double my, double res, double* x,
                              double* y) {
  *x = mx / res;
  *y = m.height - my / res;
}

}  // namespace polibot::maps
