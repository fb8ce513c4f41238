#include "polibot/planner/path_shortening.hpp"

#include <algorithm>
#include <cmath>

namespace polibot::planner {
namespace {

double length_m(const std::vector<std::array<double, 2>>& p) {
  double l = 0;
  for (size_t i = 0; i + 1 < p.size(); ++i)
    l += std::hypot(p[i + 1][0] - p[i][0], p[i + 1][1] - p[i][1]);
  return l;
}

// Visits samples (cell units) of segment a-b, <= 0.05 cell apart, both ends included.
template <class F>
bool all_samples(const PlanningGrid& g, const std::array<double, 2>& a,
                 const std::array<double, 2>& b, F&& ok) {
  const double x0 = a[0] / g.resolution_m, y0 = a[1] / g.resolution_m;
  const double x1 = b[0] / g.resolution_m, y1 = b[1] / g.resolution_m;
  const int n = std::max(1, static_cast<int>(std::ceil(std::hypot(x1 - x0, y1 - y0) / 0.05)));
  for (int q = 0; q <= n; ++q)
    if (!ok(x0 + (x1 - x0) * q / n, y0 + (y1 - y0) * q / n)) return false;
  return true;
}

bool segment_ok(const PlanningGrid& g, const std::array<double, 2>& a,
                const std::array<double, 2>& b, double need) {
  return all_samples(g, a, b, [&](double x, double y) {
    if (g.blocked(static_cast<int>(std::floor(y)), static_cast<int>(std::floor(x)))) return false;
    return g.clearance_at(x, y, need) >= need - 1e-9;
  });
}

}  // namespace

double polyline_min_clearance_cells(const PlanningGrid& g,
                                    const std::vector<std::array<double, 2>>& pts) {
  double m = 1e9;
  for (size_t i = 0; i + 1 < pts.size(); ++i)
    all_samples(g, pts[i], pts[i + 1], [&](double x, double y) {
      m = std::min(m, g.clearance_at(x, y, 1e6));
      return true;
    });
  if (pts.size() == 1)
    m = g.clearance_at(pts[0][0] / g.resolution_m, pts[0][1] / g.resolution_m, 1e6);
  return m;
}

std::vector<std::array<double, 2>> shorten_path(const PlanningGrid& g,
                                                const std::vector<std::array<double, 2>>& pts,
                                                double min_clearance_cells, ShortenStats* stats) {
  ShortenStats st;
  st.length_in_m = length_m(pts);
  if (pts.size() <= 2) {
    st.length_out_m = st.length_in_m;
    if (stats) *stats = st;
    return pts;
  }
  // The input's own clearance, a hair below so that its own segments always pass again.
  st.need_cells = std::min(min_clearance_cells, polyline_min_clearance_cells(g, pts)) - 1e-6;
  const double need = st.need_cells;
  std::vector<std::array<double, 2>> out;
  out.push_back(pts.front());
  const size_t last = pts.size() - 1;
  size_t i = 0;
  auto ok = [&](size_t j) {
    ++st.segment_checks;
    return segment_ok(g, pts[i], pts[j], need);
  };
  while (i < last) {
    // Doubling: the farthest j = i + 2^k that is visible, then bisection up to the first failure.
    size_t good = i + 1, step = 2;
    size_t bad = last + 1;
    while (true) {
      const size_t j = std::min(last, i + step);
      if (ok(j)) {
        good = j;
        if (j == last) break;
        step *= 2;
      } else {
        bad = j;
        break;
      }
    }
    while (bad != last + 1 && bad - good > 1) {
      const size_t mid = good + (bad - good) / 2;
      if (ok(mid))
        good = mid;
      else
        bad = mid;
    }
    out.push_back(pts[good]);
    i = good;
  }
  st.length_out_m = length_m(out);
  if (stats) *stats = st;
  return out;
}

}  // namespace polibot::planner
