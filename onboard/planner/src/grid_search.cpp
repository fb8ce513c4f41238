#include "polibot/planner/grid_search.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <queue>

namespace polibot::planner {

GridPath dijkstra_8(const std::vector<uint8_t>& obs, int rows, int cols, int sr, int sc, int gr,
                    int gc) {
  GridPath out;
  auto freec = [&](int r, int c) {
    return r >= 0 && c >= 0 && r < rows && c < cols && !obs[static_cast<size_t>(r) * cols + c];
  };
  if (!freec(sr, sc) || !freec(gr, gc)) return out;
  const size_t n = static_cast<size_t>(rows) * cols;
  std::vector<double> dist(n, std::numeric_limits<double>::infinity());
  std::vector<int32_t> prev(n, -1);
  using Item = std::pair<double, int32_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> pq;
  const int32_t s = sr * cols + sc, g = gr * cols + gc;
  dist[s] = 0;
  pq.push({0, s});
  while (!pq.empty()) {
    auto [d, i] = pq.top();
    pq.pop();
    if (d > dist[i]) continue;
    if (i == g) break;
    const int r = i / cols, c = i % cols;
    for (int dr = -1; dr <= 1; ++dr)
      for (int dc = -1; dc <= 1; ++dc) {
        if (!dr && !dc) continue;
        if (!freec(r + dr, c + dc)) continue;
        if (dr && dc && (!freec(r + dr, c) || !freec(r, c + dc))) continue;
        const double nd = d + ((dr && dc) ? M_SQRT2 : 1.0);
        const int32_t j = (r + dr) * cols + c + dc;
        if (nd < dist[j]) {
          dist[j] = nd;
          prev[j] = i;
          pq.push({nd, j});
        }
      }
  }
  if (!std::isfinite(dist[g])) return out;
  out.found = true;
  out.length_cells = dist[g];
  for (int32_t i = g; i >= 0; i = prev[i]) out.cells.push_back({i / cols, i % cols});
  std::reverse(out.cells.begin(), out.cells.end());
  return out;
}

GridPath grid_shortest_path(const PlanningGrid& g, const TraversabilityRule& rule, int sr, int sc,
                            int gr, int gc) {
  std::vector<uint8_t> blocked;
  traversable_mask(g, rule, &blocked);
  for (auto& b : blocked) b = !b;
  return dijkstra_8(blocked, g.rows, g.cols, sr, sc, gr, gc);
}

}  // namespace polibot::planner
