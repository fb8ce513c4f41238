// Articulation cells by Tarjan's low-link DFS (iterative), dead subtrees as intervals of the DFS
// discovery order (a DFS subtree is a contiguous range of it).
#include "polibot/planner/backbone.hpp"

#include <algorithm>

#include "polibot/planner/traversability.hpp"

namespace polibot::planner {

BackboneFinder::BackboneFinder(size_t n) : max_cells_(n) {
  for (auto* v : {&disc_, &low_, &parent_, &order_, &stack_}) v->assign(n, 0);
  diff_.assign(n + 1, 0);
  next_.assign(n, 0);
}

int BackboneFinder::find(const uint8_t* comp, int rows, int cols, int32_t s, int32_t g,
                         uint8_t* live) {
  const size_t n = static_cast<size_t>(rows) * cols;
  count_ = 0;
  if (n > max_cells_ || s < 0 || g < 0 || static_cast<size_t>(s) >= n ||
      static_cast<size_t>(g) >= n || !comp[s] || !comp[g])
    return -1;
  std::fill_n(disc_.begin(), n, -1);
  std::fill_n(diff_.begin(), n + 1, 0);
  int32_t t = 0;
  size_t top = 0;
  auto discover = [&](int32_t v, int32_t p) {
    disc_[v] = low_[v] = t;
    order_[t++] = v;
    parent_[v] = p;
    next_[v] = 0;
    stack_[top++] = v;
  };
  discover(s, -1);
  while (top > 0) {
    const int32_t v = stack_[top - 1];
    if (next_[v] < 9) {
      const int k = next_[v]++;
      if (k == 4) continue;  // (0, 0)
      const int dr = k / 3 - 1, dc = k % 3 - 1;
      const int r = v / cols, c = v - r * cols;
      if (!move_allowed(comp, rows, cols, r, c, dr, dc)) continue;
      const int32_t w = v + dr * cols + dc;
      if (disc_[w] < 0)
        discover(w, v);
      else if (w != parent_[v])
        low_[v] = std::min(low_[v], disc_[w]);
      continue;
    }
    --top;  // v finished: its subtree is order_[disc_[v] .. t)
    const int32_t p = parent_[v];
    if (p < 0) continue;
    low_[p] = std::min(low_[p], low_[v]);
    // p separates v's subtree from the rest; if the goal is not in it, it is a dead end.
    const bool goal_inside = disc_[g] >= disc_[v] && disc_[g] < t;
    if (low_[v] >= disc_[p] && !goal_inside) {
      ++diff_[disc_[v]];
      --diff_[t];
    }
  }
  count_ = t;
  std::fill_n(live, n, 0);
  int live_count = 0, depth = 0;
  for (int32_t i = 0; i < t; ++i) {
    depth += diff_[i];
    if (depth == 0) {
      live[order_[i]] = 1;
      ++live_count;
    }
  }
  return live_count;
}

void BackboneFinder::fill_dead(const uint8_t* live, double* phi) const {
  // Discovery order: a cell's DFS parent is filled (or live) before the cell.
  for (int32_t i = 0; i < count_; ++i) {
    const int32_t v = order_[i];
    if (!live[v] && parent_[v] >= 0) phi[v] = phi[parent_[v]];
  }
}

}  // namespace polibot::planner
