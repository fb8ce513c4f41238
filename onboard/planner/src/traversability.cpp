#include "polibot/planner/traversability.hpp"

namespace polibot::planner {

void traversable_mask(const PlanningGrid& g, const TraversabilityRule& rule,
                      std::vector<uint8_t>* out) {
  const size_t n = static_cast<size_t>(g.rows) * g.cols;
  out->resize(n);
  // clearance is float: compare with a small margin so that exactly 1 cell (a neighbour obstacle)
  // passes the default rule.
  const float need = static_cast<float>(rule.min_clearance_cells) - 1e-4f;
  for (size_t i = 0; i < n; ++i) (*out)[i] = !g.obstacle[i] && g.clearance[i] >= need;
}

int flood_component(const std::vector<uint8_t>& trav, int rows, int cols, int sr, int sc,
                    std::vector<uint8_t>* comp, std::vector<int32_t>* stack) {
  const size_t n = static_cast<size_t>(rows) * cols;
  comp->assign(n, 0);
  stack->clear();
  if (sr < 0 || sc < 0 || sr >= rows || sc >= cols || !trav[static_cast<size_t>(sr) * cols + sc])
    return 0;
  const uint8_t* t = trav.data();
  uint8_t* m = comp->data();
  const int32_t s = sr * cols + sc;
  m[s] = 1;
  stack->push_back(s);
  int count = 1;
  while (!stack->empty()) {
    const int32_t i = stack->back();
    stack->pop_back();
    const int r = i / cols, c = i - (i / cols) * cols;
    for (int dr = -1; dr <= 1; ++dr)
      for (int dc = -1; dc <= 1; ++dc) {
        if (!dr && !dc) continue;
        const int32_t j = i + dr * cols + dc;
        if (!move_allowed(t, rows, cols, r, c, dr, dc) || m[j]) continue;
        m[j] = 1;
        ++count;
        stack->push_back(j);
      }
  }
  return count;
}

}  // namespace polibot::planner
