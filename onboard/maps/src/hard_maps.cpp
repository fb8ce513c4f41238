#include "polibot/maps/hard_maps.hpp"

#include <random>
#include <stdexcept>

namespace polibot::maps {
namespace {
// Uniform in [0, 1) from the top 53 bits: the same numbers on every standard library (the
// distributions of <random> are implementation-defined).
double uniform01(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }
uint64_t below(std::mt19937_64& rng, uint64_t n) { return rng() % n; }  // n << 2^64: bias ~0
}  // namespace

std::vector<uint8_t> random_obstacle_map(int rows, int cols, double density, uint64_t seed) {
  if (rows < 1 || cols < 1 || !(density >= 0 && density <= 1))
    throw std::invalid_argument("random_obstacle_map: rows, cols >= 1 and density in [0, 1]");
  std::mt19937_64 rng(seed);
  std::vector<uint8_t> m(static_cast<size_t>(rows) * cols);
  for (auto& v : m) v = uniform01(rng) < density;
  return m;
}

std::vector<uint8_t> maze_map(int rows, int cols, uint64_t seed) {
  if (rows < 3 || cols < 3) throw std::invalid_argument("maze_map: rows, cols >= 3");
  std::vector<uint8_t> m(static_cast<size_t>(rows) * cols, 1);
  const int mr = (rows - 1) / 2, mc = (cols - 1) / 2;  // maze cells at (2i+1, 2j+1)
  std::vector<uint8_t> seen(static_cast<size_t>(mr) * mc, 0);
  std::vector<int> stack;
  std::mt19937_64 rng(seed);
  auto open = [&](int r, int c) { m[static_cast<size_t>(r) * cols + c] = 0; };
  stack.push_back(0);
  seen[0] = 1;
  open(1, 1);
  const int di[4] = {0, 0, 1, -1}, dj[4] = {1, -1, 0, 0};
  while (!stack.empty()) {
    const int k = stack.back(), i = k / mc, j = k % mc;
    int cand[4], nc = 0;
    for (int d = 0; d < 4; ++d) {
      const int ii = i + di[d], jj = j + dj[d];
      if (ii >= 0 && jj >= 0 && ii < mr && jj < mc && !seen[ii * mc + jj]) cand[nc++] = d;
    }
    if (nc == 0) {
      stack.pop_back();
      continue;
    }
    const int d = cand[below(rng, nc)];
    const int ii = i + di[d], jj = j + dj[d];
    seen[ii * mc + jj] = 1;
    open(2 * i + 1 + di[d], 2 * j + 1 + dj[d]);  // the wall between
    open(2 * ii + 1, 2 * jj + 1);
    stack.push_back(ii * mc + jj);
  }
  return m;
}

std::vector<std::array<int, 4>> random_queries(const std::vector<uint8_t>& obs, int rows, int cols,
                                               int n, uint64_t seed) {
  std::vector<int32_t> free_cells;
  for (size_t i = 0; i < obs.size(); ++i)
    if (!obs[i]) free_cells.push_back(static_cast<int32_t>(i));
  if (free_cells.size() < 2 || obs.size() != static_cast<size_t>(rows) * cols)
    throw std::invalid_argument("random_queries: needs >= 2 free cells and rows*cols cells");
  std::mt19937_64 rng(seed);
  std::vector<std::array<int, 4>> q;
  while (static_cast<int>(q.size()) < n) {
    const int32_t a = free_cells[below(rng, free_cells.size())];
    const int32_t b = free_cells[below(rng, free_cells.size())];
    if (a == b) continue;
    q.push_back({a / cols, a % cols, b / cols, b % cols});
  }
  return q;
}

}  // namespace polibot::maps
