#pragma once
// Seeded generators of hard planning maps (issue 20), library polibot_maps: dense uniform random
// obstacle fields (the MovingAI `random512-40` kind) and perfect mazes with 1-cell corridors, plus
// random query pairs on free cells. Occupancy in the planner's row convention (1 = obstacle,
// rows*cols row-major). Deterministic: same arguments -> same map (std::mt19937_64, explicit seed).
#include <array>
#include <cstdint>
#include <vector>

namespace polibot::maps {

// Every cell an obstacle with probability density (0..1).
std::vector<uint8_t> random_obstacle_map(int rows, int cols, double density, uint64_t seed);

// Perfect maze (recursive backtracker, a spanning tree of the odd cells): corridors and walls one
// cell wide, every free cell connected, exactly one path between two free cells. The border row /
// column is wall; with even rows/cols the last row/column is wall as well.
std::vector<uint8_t> maze_map(int rows, int cols, uint64_t seed);

// n (start, goal) pairs of distinct free cells {sr, sc, gr, gc}, uniform over the free cells
// (solvable or not; throws std::invalid_argument when fewer than 2 free cells).
std::vector<std::array<int, 4>> random_queries(const std::vector<uint8_t>& obstacle, int rows,
                                               int cols, int n, uint64_t seed);

}  // namespace polibot::maps
