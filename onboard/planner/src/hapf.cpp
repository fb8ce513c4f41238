#include "polibot/planner/hapf.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "polibot/maps/terrain_analysis.hpp"
#include "polibot/planner/traversability.hpp"

namespace polibot::planner {
namespace {

constexpr int kDr[8] = {0, 0, 1, -1, 1, 1, -1, -1};
constexpr int kDc[8] = {1, -1, 0, 0, 1, -1, 1, -1};

// The grid seen by the tracer: walls are obstacles and cells outside `allowed` (the component).
struct Field {
  const PlanningGrid& g;
  const double* phi;
  const uint8_t* allowed;  // nullptr: every free cell
  bool blocked(int r, int c) const {
    return g.blocked(r, c) || (allowed && !allowed[g.index(r, c)]);
  }
  double at(size_t i) const { return phi[i]; }
};

inline double phi_or(const Field& f, int r, int c, double centre) {
  return f.blocked(r, c) ? centre : f.phi[f.g.index(r, c)];  // Neumann mirror
}

// Cell-centred gradient (per cell), walls mirrored.
inline void cell_gradient(const Field& f, int r, int c, double* gx, double* gy) {
  const double p = f.phi[f.g.index(r, c)];
  *gx = 0.5 * (phi_or(f, r, c + 1, p) - phi_or(f, r, c - 1, p));
  *gy = 0.5 * (phi_or(f, r + 1, c, p) - phi_or(f, r - 1, c, p));
}

// Bilinear over the (up to) four open cell centres around point (x, y) in cell units.
template <class F>
bool bilinear(const Field& f, double x, double y, F&& fn) {
  const double u = x - 0.5, v = y - 0.5;
  const int c0 = static_cast<int>(std::floor(u)), r0 = static_cast<int>(std::floor(v));
  const double fu = u - c0, fv = v - r0;
  double wsum = 0;
  for (int dr = 0; dr <= 1; ++dr)
    for (int dc = 0; dc <= 1; ++dc) {
      const int r = r0 + dr, c = c0 + dc;
      if (f.blocked(r, c)) continue;
      const double w = (dc ? fu : 1 - fu) * (dr ? fv : 1 - fv);
      if (w <= 0) continue;
      fn(r, c, w);
      wsum += w;
    }
  return wsum > 0;
}

bool phi_at(const Field& f, double x, double y, double* out) {
  double acc = 0, ws = 0;
  const bool ok = bilinear(f, x, y, [&](int r, int c, double w) {
    acc += w * f.phi[f.g.index(r, c)];
    ws += w;
  });
  if (!ok) {
    const int r = static_cast<int>(std::floor(y)), c = static_cast<int>(std::floor(x));
    if (f.blocked(r, c)) return false;
    *out = f.phi[f.g.index(r, c)];
    return true;
  }
  *out = acc / ws;
  return true;
}

bool grad_at(const Field& f, double x, double y, double* gx, double* gy) {
  double ax = 0, ay = 0, ws = 0;
  const bool ok = bilinear(f, x, y, [&](int r, int c, double w) {
    double cx, cy;
    cell_gradient(f, r, c, &cx, &cy);
    ax += w * cx;
    ay += w * cy;
    ws += w;
  });
  if (!ok) return false;
  *gx = ax / ws;
  *gy = ay / ws;
  return true;
}

// Continuous (off-centre) streamline points keep this much more than the rule's clearance, so
// that the straight segment from any of them to its cell centre keeps the clearance too (for a
// point within 0.71 cell of a centre that is >= c from every obstacle centre, a margin m with
// (c + m)² >= c² + 0.5 suffices: 0.23 for c = 1). In passages narrower than that the tracer
// moves between cell centres.
constexpr double kContinuousMargin = 0.25;

// Samples (<= 0.05 cell apart, cell units) of the segment from (x0, y0) to (x1, y1), the end
// included, are in allowed cells and keep `need` from every obstacle centre.
bool segment_clear(const Field& f, double x0, double y0, double x1, double y1, double need) {
  const int n = std::max(1, static_cast<int>(std::ceil(std::hypot(x1 - x0, y1 - y0) / 0.05)));
  for (int q = 1; q <= n; ++q) {
    const double x = x0 + (x1 - x0) * q / n, y = y0 + (y1 - y0) * q / n;
    if (f.blocked(static_cast<int>(std::floor(y)), static_cast<int>(std::floor(x)))) return false;
    if (f.g.clearance_at(x, y, need) < need - 1e-9) return false;
  }
  return true;
}

}  // namespace

const char* plan_status_name(PlanStatus s) {
  switch (s) {
    case PlanStatus::kOk:
      return "OK";
    case PlanStatus::kNoPath:
      return "NO_PATH";
    case PlanStatus::kStartOffMap:
      return "START_OFF_MAP";
    case PlanStatus::kGoalOffMap:
      return "GOAL_OFF_MAP";
    case PlanStatus::kStartInObstacle:
      return "START_IN_OBSTACLE";
    case PlanStatus::kGoalInObstacle:
      return "GOAL_IN_OBSTACLE";
    case PlanStatus::kSolverFailed:
      return "SOLVER_FAILED";
  }
  return "?";
}

bool trace_streamline(const PlanningGrid& g, const double* phi, double x0, double y0,
                      const double goal_m[2], double goal_tol_m, double step_cells,
                      double min_clear, int max_points, std::vector<std::array<double, 2>>* out,
                      const uint8_t* allowed) {
  out->clear();
  const Field f{g, phi, allowed};
  const double res = g.resolution_m;
  double x = x0 / res, y = y0 / res;  // cell units
  const double gx_goal = goal_m[0] / res, gy_goal = goal_m[1] / res, tol = goal_tol_m / res;
  if (f.blocked(static_cast<int>(std::floor(y)), static_cast<int>(std::floor(x)))) return false;
  out->push_back({x0, y0});
  double cur_phi = 0;
  if (!phi_at(f, x, y, &cur_phi)) return false;
  bool discrete_only = false;
  // Every accepted point keeps `need` = min(min_clear, clearance at the previous point) from the
  // obstacle centres, and so does every sample (<= 0.05 cell apart) of the segment to it.
  while (static_cast<int>(out->size()) < max_points) {
    const double need = std::min(min_clear, g.clearance_at(x, y, min_clear));
    if (std::hypot(x - gx_goal, y - gy_goal) <= tol &&
        segment_clear(f, x, y, gx_goal, gy_goal, need)) {
      out->push_back({goal_m[0], goal_m[1]});
      return true;
    }
    bool moved = false;
    double ddx, ddy;
    if (!discrete_only && grad_at(f, x, y, &ddx, &ddy)) {
      const double n = std::hypot(ddx, ddy);
      if (n > 1e-12 && std::isfinite(n)) {
        const double qx = x - step_cells * ddx / n, qy = y - step_cells * ddy / n;
        double qphi;
        const int qr = static_cast<int>(std::floor(qy)), qc = static_cast<int>(std::floor(qx));
        if (!f.blocked(qr, qc) && phi_at(f, qx, qy, &qphi) && qphi < cur_phi &&
            segment_clear(f, x, y, qx, qy, need + kContinuousMargin)) {
          x = qx;
          y = qy;
          cur_phi = qphi;
          moved = true;
        }
      }
    }
    if (!moved) {
      // Discrete steepest descent between cell centres (the moves of the traversability rule):
      // first to the centre of the current cell, then to the lowest coupled neighbour below the
      // current φ. If only the centre's own value is beaten (the continuous steps went below every
      // neighbour centre), the rest of the line is discrete: cell values then decrease strictly,
      // so the line cannot cycle, and on a solved field it ends at the goal.
      const int r = static_cast<int>(std::floor(y)), c = static_cast<int>(std::floor(x));
      const double here = phi[g.index(r, c)];
      int bk = -1, bk_here = -1;
      double best = std::min(here, cur_phi), best_here = here;
      for (int k = 0; k < 8; ++k) {
        const int rr = r + kDr[k], cc = c + kDc[k];
        if (f.blocked(rr, cc)) continue;
        if (k >= 4 && (f.blocked(rr, c) || f.blocked(r, cc))) continue;
        const double v = phi[g.index(rr, cc)];
        if (v < best) {
          best = v;
          bk = k;
        }
        if (v < best_here) {
          best_here = v;
          bk_here = k;
        }
      }
      if (bk < 0 && bk_here >= 0) {
        bk = bk_here;
        best = best_here;
        discrete_only = true;
      }
      if (bk < 0) return false;  // a local minimum of an unconverged field
      if (std::fabs(x - (c + 0.5)) > 1e-9 || std::fabs(y - (r + 0.5)) > 1e-9) {
        if (!segment_clear(f, x, y, c + 0.5, r + 0.5, need)) return false;
        x = c + 0.5;
        y = r + 0.5;
        out->push_back({x * res, y * res});
        if (static_cast<int>(out->size()) >= max_points) return false;
      }
      x = c + kDc[bk] + 0.5;  // centre to centre: an allowed move keeps >= 1 cell everywhere
      y = r + kDr[bk] + 0.5;
      cur_phi = best;
    }
    out->push_back({x * res, y * res});
  }
  return false;
}

PathMetrics path_metrics(const PlanningGrid& g, const std::vector<std::array<double, 2>>& pts,
                         const SinkageModel& sinkage) {
  return path_metrics(g, pts.data(), pts.size(), sinkage);
}

PathMetrics path_metrics(const PlanningGrid& g, const std::array<double, 2>* pts, size_t n_pts,
                         const SinkageModel& sinkage) {
  PathMetrics m;
  if (n_pts == 0) return m;
  const double res = g.resolution_m;
  double min_clear = std::numeric_limits<double>::infinity();
  double slope_acc = 0, sink_acc = 0, len = 0;
  for (size_t i = 0; i < n_pts; ++i) {
    min_clear = std::min(min_clear, g.clearance_at(pts[i][0] / res, pts[i][1] / res, 1e6));
    if (i + 1 == n_pts) break;
    const double dx = pts[i + 1][0] - pts[i][0], dy = pts[i + 1][1] - pts[i][1];
    const double l = std::hypot(dx, dy);
    if (l <= 0) continue;
    const double mx = 0.5 * (pts[i][0] + pts[i + 1][0]), my = 0.5 * (pts[i][1] + pts[i + 1][1]);
    const int r = std::clamp(g.row_of(my), 0, g.rows - 1),
              c = std::clamp(g.col_of(mx), 0, g.cols - 1);
    const size_t k = g.index(r, c);
    const double th = std::atan2(dy, dx);
    const double delta = std::atan(g.slx[k] * std::cos(th) + g.sly[k] * std::sin(th));   // Eq. 3.72
    const double gamma = std::atan(-g.slx[k] * std::sin(th) + g.sly[k] * std::cos(th));  // Eq. 3.73
    slope_acc += l * g.sl[k];
    sink_acc += l * sinkage.sinkage_m(delta, gamma, g.material[k]);
    len += l;
  }
  m.length_m = len;
  m.min_clearance_m = std::isfinite(min_clear) ? min_clear * res : 0.0;
  m.mean_slope = len > 0 ? slope_acc / len : 0.0;
  m.mean_sinkage_m = len > 0 ? sink_acc / len : 0.0;
  return m;
}

namespace {
double raw_cost(const PathMetrics& m, int k) {
  switch (k) {
    case 0:
      return m.min_clearance_m;
    case 1:
      return m.length_m;
    case 2:
      return m.mean_slope;
    default:
      return m.mean_sinkage_m;
  }
}

// c_k of one path given the set's range [lo, hi]: c1 rewards clearance (Eq. 3.58), c2..c4
// penalize length, slope, sinkage (Eqs. 3.59-3.61); 0 when the set does not vary.
double normalized_cost(int k, double v, double lo, double hi) {
  const double range = hi - lo;
  return range > 0 ? (k == 0 ? (hi - v) / range : (v - lo) / range) : 0.0;
}
}  // namespace

void score_candidates(std::vector<CandidatePath>& cands, const std::array<double, 4>& w,
                      int* best) {
  double lo[4], hi[4];
  for (int k = 0; k < 4; ++k) {
    lo[k] = std::numeric_limits<double>::infinity();
    hi[k] = -lo[k];
  }
  for (const auto& p : cands)
    if (p.reached_goal)
      for (int k = 0; k < 4; ++k) {
        lo[k] = std::min(lo[k], raw_cost(p.scored_metrics(), k));
        hi[k] = std::max(hi[k], raw_cost(p.scored_metrics(), k));
      }
  *best = -1;
  double best_total = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < cands.size(); ++i) {
    auto& p = cands[i];
    if (!p.reached_goal) {
      p.c = {1, 1, 1, 1};
      p.total = 1;
      continue;
    }
    for (int k = 0; k < 4; ++k)
      p.c[k] = normalized_cost(k, raw_cost(p.scored_metrics(), k), lo[k], hi[k]);
    p.total = w[0] * p.c[0] + w[1] * p.c[1] + w[2] * p.c[2] + w[3] * p.c[3];  // Eq. 3.55
    if (p.total < best_total - 1e-15) {
      best_total = p.total;
      *best = static_cast<int>(i);
    }
  }
}

int best_of_pooled(const PathMetrics* m, int n, const std::array<double, 4>& w, double* totals) {
  double lo[4], hi[4];
  for (int k = 0; k < 4; ++k) {
    lo[k] = std::numeric_limits<double>::infinity();
    hi[k] = -lo[k];
  }
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < 4; ++k) {
      lo[k] = std::min(lo[k], raw_cost(m[i], k));
      hi[k] = std::max(hi[k], raw_cost(m[i], k));
    }
  int best = -1;
  double best_total = std::numeric_limits<double>::infinity();
  for (int i = 0; i < n; ++i) {
    double total = 0;
    for (int k = 0; k < 4; ++k) total += w[k] * normalized_cost(k, raw_cost(m[i], k), lo[k], hi[k]);
    if (totals) totals[i] = total;
    if (total < best_total - 1e-15) {
      best_total = total;
      best = i;
    }
  }
  return best;
}

void GlobalPlan::set_candidate_count(size_t n) {
  while (candidates.size() > n) {
    spare.push_back(std::move(candidates.back()));
    candidates.pop_back();
  }
  while (candidates.size() < n) {
    if (spare.empty()) {
      candidates.emplace_back();
    } else {
      candidates.push_back(std::move(spare.back()));
      spare.pop_back();
    }
    CandidatePath& c = candidates.back();  // a fresh candidate, keeping the points capacity
    c.heading_rad = 0;
    c.reached_goal = false;
    c.points.clear();
    c.metrics = PathMetrics{};
    c.c = {0, 0, 0, 0};
    c.total = 0;
    c.duplicate = false;
    c.method = PathMethod::kStreamline;
    c.shortened.clear();
    c.shortened_metrics = PathMetrics{};
    c.shorten_stats = ShortenStats{};
  }
}

void GlobalPlan::reserve(int max_candidates, size_t max_points) {
  const size_t n = static_cast<size_t>(std::max(1, max_candidates));
  set_candidate_count(n);
  for (auto& c : candidates) {
    c.points.reserve(max_points);
    c.shortened.reserve(max_points);
  }
  spare.reserve(n);
  candidates.reserve(n);
  detail.reserve(256);
}

const char* path_method_name(PathMethod m) {
  switch (m) {
    case PathMethod::kStreamline:
      return "streamline";
    case PathMethod::kSteepestDescent:
      return "steepest_descent";
    case PathMethod::kBackboneGridPath:
      return "backbone_grid_path";
    case PathMethod::kDirect:
      return "direct";
  }
  return "?";
}

GlobalPlanner::GlobalPlanner(int max_rows, int max_cols)
    : solver_(max_rows, max_cols),
      backbone_(static_cast<size_t>(std::max(0, max_rows)) * std::max(0, max_cols)),
      max_rows_(max_rows),
      max_cols_(max_cols) {
  const size_t n = static_cast<size_t>(std::max(0, max_rows)) * std::max(0, max_cols);
  live_.reserve(n);
  phi_.reserve(n);
  type_.reserve(n);
  traversable_.reserve(n);
  component_.reserve(n);
  label_stack_.reserve(n);  // the flood-fill stack never holds more than every cell once
  parent_.reserve(n);
  heap_.reserve(n);  // A*: about one push per cell (more may allocate, fallback only)
  dist_.reserve(n);
}

bool GlobalPlanner::backbone_astar(const PlanningGrid& g, int sr, int sc, int gr, int gc,
                                   std::vector<std::array<double, 2>>* out) {
  const size_t n = static_cast<size_t>(g.rows) * g.cols;
  parent_.assign(n, -2);  // -2 not reached, -1 the start
  dist_.assign(n, std::numeric_limits<double>::infinity());
  heap_.clear();
  const int32_t s = sr * g.cols + sc, goal = gr * g.cols + gc;
  auto later = [](const std::pair<double, int32_t>& a, const std::pair<double, int32_t>& b) {
    return a.first > b.first || (a.first == b.first && a.second > b.second);  // min-heap, stable
  };
  auto octile = [&](int32_t i) {  // admissible and consistent for 8-connected unit moves
    const int dr = std::abs(i / g.cols - gr), dc = std::abs(i % g.cols - gc);
    return std::max(dr, dc) + (M_SQRT2 - 1.0) * std::min(dr, dc);
  };
  parent_[s] = -1;
  dist_[s] = 0;
  heap_.push_back({octile(s), s});
  bool found = false;
  while (!heap_.empty()) {
    std::pop_heap(heap_.begin(), heap_.end(), later);
    const auto [f, i] = heap_.back();
    heap_.pop_back();
    if (f > dist_[i] + octile(i) + 1e-9) continue;  // stale entry
    if (i == goal) {
      found = true;
      break;
    }
    const int r = i / g.cols, c = i % g.cols;
    for (int dr = -1; dr <= 1; ++dr)
      for (int dc = -1; dc <= 1; ++dc) {
        if ((!dr && !dc) || !move_allowed(live_.data(), g.rows, g.cols, r, c, dr, dc)) continue;
        const int32_t j = i + dr * g.cols + dc;
        const double d = dist_[i] + ((dr && dc) ? M_SQRT2 : 1.0);
        if (d >= dist_[j]) continue;
        dist_[j] = d;
        parent_[j] = i;
        heap_.push_back({d + octile(j), j});
        std::push_heap(heap_.begin(), heap_.end(), later);
      }
  }
  out->clear();
  if (!found) return false;
  const double res = g.resolution_m;
  for (int32_t i = goal; i >= 0; i = parent_[i])
    out->push_back({(i % g.cols + 0.5) * res, (i / g.cols + 0.5) * res});
  std::reverse(out->begin(), out->end());
  return true;
}

int GlobalPlanner::max_streamline_points(int rows, int cols, const HapfParams& P) {
  return static_cast<int>(8 * (rows + cols) / P.step_cells) + 16;
}

void GlobalPlanner::reserve_plan(const HapfParams& P, GlobalPlan* out) {
  const int max_points = max_streamline_points(max_rows_, max_cols_, P);
  line_.reserve(static_cast<size_t>(max_points));
  // n_headings streamlines + the steepest-descent fallback; +1 point for the start, +1 for the
  // start point before the escape cell (start escape).
  out->reserve(P.n_headings + 1, static_cast<size_t>(max_points) + 2);
  out->shortened.reserve(static_cast<size_t>(max_points) + 2);
  shortener_.reserve(static_cast<size_t>(max_points) + 1);
}

bool GlobalPlanner::sample_phi(const PlanningGrid& grid, double x_m, double y_m,
                               double* out) const {
  if (rows_ != grid.rows || cols_ != grid.cols || !grid.contains(x_m, y_m)) return false;
  const Field f{grid, phi_.data(), nullptr};
  return phi_at(f, x_m / grid.resolution_m, y_m / grid.resolution_m, out);
}

GlobalPlan GlobalPlanner::plan(const PlanningGrid& g, const double start[2], const double goal[2],
                               const HapfParams& P, const SinkageModel& sinkage) {
  GlobalPlan out;
  plan(g, start, goal, P, sinkage, &out);
  return out;
}

namespace {

// Texts go through a fixed buffer into the reserved detail string (no allocation).
void fail(GlobalPlan& out, PlanStatus s, const char* buf) {
  out.status = s;
  out.detail.assign(buf);
}

void reset_plan(GlobalPlan& out) {
  out.status = PlanStatus::kSolverFailed;
  out.best = -1;
  out.solve = SolveStats{};
  out.detail.clear();
  out.escaped_m = 0;
  out.set_candidate_count(0);
  out.shortened.clear();
  out.shortened_metrics = PathMetrics{};
  out.shorten_stats = ShortenStats{};
}

bool point_on_map(const PlanningGrid& g, const double p[2]) {
  return std::isfinite(p[0]) && std::isfinite(p[1]) && g.contains(p[0], p[1]);
}

// The request before any cell is looked at: both points on the map, the grid within the limits.
PlanStatus check_request(const PlanningGrid& g, const double start[2], const double goal[2],
                         int max_rows, int max_cols, char* buf, size_t len) {
  if (!point_on_map(g, start)) {
    std::snprintf(buf, len, "start off the map: (%.2f, %.2f) m, map is %.2f x %.2f m", start[0],
                  start[1], g.cols * g.resolution_m, g.rows * g.resolution_m);
    return PlanStatus::kStartOffMap;
  }
  if (!point_on_map(g, goal)) {
    std::snprintf(buf, len, "goal off the map: (%.2f, %.2f) m, map is %.2f x %.2f m", goal[0],
                  goal[1], g.cols * g.resolution_m, g.rows * g.resolution_m);
    return PlanStatus::kGoalOffMap;
  }
  if (g.rows > max_rows || g.cols > max_cols) {
    std::snprintf(buf, len, "grid %d x %d exceeds the planner's %d x %d", g.rows, g.cols, max_rows,
                  max_cols);
    return PlanStatus::kSolverFailed;
  }
  return PlanStatus::kOk;
}

// Start and goal in the same cell: the straight segment.
void plan_direct(const PlanningGrid& g, const double start[2], const double goal[2],
                 const SinkageModel& sinkage, GlobalPlan& out) {
  out.set_candidate_count(1);
  CandidatePath& p = out.candidates[0];
  p.reached_goal = true;
  p.method = PathMethod::kDirect;
  p.points.push_back({start[0], start[1]});
  p.points.push_back({goal[0], goal[1]});
  p.metrics = path_metrics(g, p.points, sinkage);
  out.best = 0;
  out.status = PlanStatus::kOk;
}

void keep_line(const PlanningGrid& g, const double start[2],
               const std::vector<std::array<double, 2>>& line, const SinkageModel& sinkage,
               CandidatePath& p) {  // start point + the streamline
  p.points.push_back({start[0], start[1]});
  p.points.insert(p.points.end(), line.begin(), line.end());
  p.metrics = path_metrics(g, p.points, sinkage);
}

bool any_reached(const std::vector<CandidatePath>& cands) {
  bool any = false;
  for (const auto& c : cands) any = any || c.reached_goal;
  return any;
}

// Every one of 21 resampled points of a within tol of b's.
bool same_path(const CandidatePath& a, const CandidatePath& b, double tol) {
  auto at = [](const CandidatePath& p, double s) {
    const size_t i = static_cast<size_t>(s * (p.points.size() - 1));
    return p.points[i];
  };
  bool same = true;
  for (int s = 0; s <= 20 && same; ++s) {
    const auto pa = at(a, s / 20.0), pb = at(b, s / 20.0);
    same = std::hypot(pa[0] - pb[0], pa[1] - pb[1]) <= tol;
  }
  return same;
}

// Mark duplicates (every resampled point within one cell of an earlier candidate's).
void mark_duplicates(std::vector<CandidatePath>& cands, double tol) {
  for (size_t i = 0; i < cands.size(); ++i)
    for (size_t j = 0; j < i && cands[i].reached_goal; ++j) {
      if (!cands[j].reached_goal || cands[j].duplicate) continue;
      if (same_path(cands[i], cands[j], tol)) cands[i].duplicate = true;
    }
}

}  // namespace

bool GlobalPlanner::escape_start(const PlanningGrid& g, const double start[2], const HapfParams& P,
                                 PlanCells& e, GlobalPlan& out) {
  const double radius = P.start_escape_m;
  if (!std::isfinite(radius) || radius <= 0 || !traversable_[g.index(e.gr, e.gc)]) return false;
  // The goal's component: the cell escaped to can reach the goal (and is the start's component).
  const int cells =
      flood_component(traversable_, g.rows, g.cols, e.gr, e.gc, &component_, &label_stack_);
  const double res = g.resolution_m;
  const int k = static_cast<int>(std::ceil(radius / res)) + 1;
  int br = -1, bc = -1;
  double bd = std::numeric_limits<double>::infinity();
  for (int r = std::max(0, e.sr - k); r <= std::min(g.rows - 1, e.sr + k); ++r)
    for (int c = std::max(0, e.sc - k); c <= std::min(g.cols - 1, e.sc + k); ++c) {
      if (!component_[g.index(r, c)]) continue;
      const double d = std::hypot((c + 0.5) * res - start[0], (r + 0.5) * res - start[1]);
      if (d <= radius && d < bd) {  // scan order: ties keep the lowest row, then column
        bd = d;
        br = r;
        bc = c;
      }
    }
  if (br < 0) return false;
  e.sr = br;
  e.sc = bc;
  out.escaped_m = std::max(bd, 1e-9);  // > 0 marks the escape even at the cell centre
  out.component_cells = cells;
  return true;
}

PlanStatus GlobalPlanner::check_cells(const PlanningGrid& g, const double start[2], PlanCells& e,
                                      const HapfParams& P, GlobalPlan& out, char* buf, size_t len) {
  // The traversability rule: the start and goal cells must keep the clearance themselves.
  traversable_mask(g, TraversabilityRule{P.min_clearance_cells}, &traversable_);
  const PlanCells e0 = e;
  if (!traversable_[g.index(e.sr, e.sc)] && escape_start(g, start, P, e, out)) {
    std::snprintf(buf, len,
                  "start escaped %.2f m: start cell (row %d, col %d) is %s; planned from cell "
                  "(row %d, col %d)",
                  out.escaped_m, e0.sr, e0.sc,
                  g.obstacle[g.index(e0.sr, e0.sc)] ? "an obstacle" : "too close to an obstacle",
                  e.sr, e.sc);
    out.detail.assign(buf);
    return PlanStatus::kOk;
  }
  const bool escape_on = std::isfinite(P.start_escape_m) && P.start_escape_m > 0;
  char beyond[64] = "";
  if (escape_on)
    std::snprintf(beyond, sizeof beyond, " (no traversable cell within %.2f m)", P.start_escape_m);
  if (g.obstacle[g.index(e.sr, e.sc)]) {
    std::snprintf(buf, len, "start cell (row %d, col %d) is an obstacle%s", e.sr, e.sc, beyond);
    return PlanStatus::kStartInObstacle;
  }
  if (g.obstacle[g.index(e.gr, e.gc)]) {
    std::snprintf(buf, len, "goal cell (row %d, col %d) is an obstacle", e.gr, e.gc);
    return PlanStatus::kGoalInObstacle;
  }
  if (!traversable_[g.index(e.sr, e.sc)] || !traversable_[g.index(e.gr, e.gc)]) {
    const bool s_bad = !traversable_[g.index(e.sr, e.sc)];
    std::snprintf(buf, len, "%s cell (row %d, col %d) is closer than %.2f cells to an obstacle%s",
                  s_bad ? "start" : "goal", s_bad ? e.sr : e.gr, s_bad ? e.sc : e.gc,
                  P.min_clearance_cells, s_bad ? beyond : "");
    return s_bad ? PlanStatus::kStartInObstacle : PlanStatus::kGoalInObstacle;
  }
  out.component_cells =
      flood_component(traversable_, g.rows, g.cols, e.sr, e.sc, &component_, &label_stack_);
  if (!component_[g.index(e.gr, e.gc)]) {
    std::snprintf(buf, len,
                  "goal unreachable: no 8-connected path without corner cutting keeping %.2f cells "
                  "from obstacles (the start's component has %d cells)",
                  P.min_clearance_cells, out.component_cells);
    return PlanStatus::kNoPath;
  }
  return PlanStatus::kOk;
}

void GlobalPlanner::solve_potential(const PlanningGrid& g, const PlanCells& e, const HapfParams& P,
                                    GlobalPlan& out) {
  rows_ = g.rows;
  cols_ = g.cols;
  const size_t n = static_cast<size_t>(rows_) * cols_;
  // Solve on the start's component only, without its dead ends: every other cell is a wall.
  live_.resize(n);
  out.backbone_cells =
      backbone_.find(component_.data(), rows_, cols_, static_cast<int32_t>(g.index(e.sr, e.sc)),
                     static_cast<int32_t>(g.index(e.gr, e.gc)), live_.data());
  type_.assign(n, kCellObstacle);
  phi_.assign(n, 0.0);
  for (size_t i = 0; i < n; ++i)
    if (live_[i]) type_[i] = kCellFree;
  type_[g.index(e.sr, e.sc)] = kCellDirichlet;
  phi_[g.index(e.sr, e.sc)] = P.phi_start;  // Eq. 3.51
  type_[g.index(e.gr, e.gc)] = kCellDirichlet;
  phi_[g.index(e.gr, e.gc)] = P.phi_goal;  // Eq. 3.52
  P.solver.progress("backbone", out.backbone_cells, out.component_cells, 0.0);
  out.solve = solver_.solve(rows_, cols_, type_.data(), phi_.data(), P.solver);
  backbone_.fill_dead(live_.data(), phi_.data());  // exact constants in the dead ends
}

void GlobalPlanner::trace_headings(const PlanningGrid& g, const double start[2],
                                   const double goal[2], const PlanCells& e, const HapfParams& P,
                                   const SinkageModel& sinkage, GlobalPlan& out) {
  const int max_points = max_streamline_points(rows_, cols_, P);
  const double tol_m = g.resolution_m;
  const uint8_t* allowed = live_.data();  // the tracers stay on the backbone
  out.set_candidate_count(static_cast<size_t>(std::max(0, P.n_headings)));
  for (int k = 0; k < P.n_headings; ++k) {
    P.solver.progress("streamlines", k, P.n_headings, 0.0);
    CandidatePath& p = out.candidates[k];
    p.heading_rad = 2 * M_PI * k / P.n_headings;
    p.method = PathMethod::kStreamline;
    const double x0 = (e.sc + 0.5) * g.resolution_m +
                      P.start_offset_cells * g.resolution_m * std::cos(p.heading_rad);
    const double y0 = (e.sr + 0.5) * g.resolution_m +
                      P.start_offset_cells * g.resolution_m * std::sin(p.heading_rad);
    // A heading whose first point comes closer to an obstacle than the start itself is unusable.
    const double res = g.resolution_m;
    const double need =
        std::min(P.min_clearance_cells, g.clearance_at(start[0] / res, start[1] / res));
    if (!g.contains(x0, y0) || g.clearance_at(x0 / res, y0 / res) < need - 1e-9) continue;
    // The straight segment from the start to the first point must keep the clearance as well.
    if (!segment_clear(Field{g, phi_.data(), allowed}, start[0] / res, start[1] / res, x0 / res,
                       y0 / res, need + kContinuousMargin))
      continue;
    p.reached_goal = trace_streamline(g, phi_.data(), x0, y0, goal, tol_m, P.step_cells,
                                      P.min_clearance_cells, max_points, &line_, allowed);
    if (p.reached_goal) keep_line(g, start, line_, sinkage, p);
  }
}

bool GlobalPlanner::trace_steepest_descent(const PlanningGrid& g, const double start[2],
                                           const double goal[2], const PlanCells& e,
                                           const HapfParams& P, const SinkageModel& sinkage,
                                           GlobalPlan& out) {
  const int max_points = max_streamline_points(rows_, cols_, P);
  const double tol_m = g.resolution_m;
  const uint8_t* allowed = live_.data();  // the tracers stay on the backbone
  out.set_candidate_count(out.candidates.size() + 1);
  CandidatePath& p = out.candidates.back();
  p.heading_rad = -1;
  p.method = PathMethod::kSteepestDescent;
  // As long as the component allows (a maze corridor can be far longer than the map's sides).
  const int long_points = std::max(max_points, 2 * out.backbone_cells + 16);
  p.reached_goal = trace_streamline(g, phi_.data(), (e.sc + 0.5) * g.resolution_m,
                                    (e.sr + 0.5) * g.resolution_m, goal, tol_m, P.step_cells,
                                    P.min_clearance_cells, long_points, &line_, allowed);
  if (p.reached_goal) keep_line(g, start, line_, sinkage, p);
  return p.reached_goal;
}

void GlobalPlanner::backbone_grid_path(const PlanningGrid& g, const double start[2],
                                       const double goal[2], const PlanCells& e,
                                       const SinkageModel& sinkage, GlobalPlan& out) {
  CandidatePath& p = out.candidates.back();
  p.method = PathMethod::kBackboneGridPath;
  p.reached_goal = backbone_astar(g, e.sr, e.sc, e.gr, e.gc, &line_);
  if (p.reached_goal) {  // the exact endpoints, then the cell centres
    p.points.push_back({start[0], start[1]});
    p.points.insert(p.points.end(), line_.begin(), line_.end());
    p.points.push_back({goal[0], goal[1]});
    p.metrics = path_metrics(g, p.points, sinkage);
  }
}

// shorten.all_candidates: every candidate that reached the goal, before the choice.
void GlobalPlanner::shorten_candidates(const PlanningGrid& g, const HapfParams& P,
                                       const SinkageModel& sinkage, GlobalPlan& out) {
  if (!P.shorten.enabled || !P.shorten.all_candidates) return;
  for (auto& c : out.candidates) {
    if (!c.reached_goal) continue;
    P.solver.progress("shortening", static_cast<int>(&c - out.candidates.data()),
                      static_cast<int>(out.candidates.size()), 0.0);
    const ShortenStatus s =
        shortener_.shorten(g, c.points.data(), c.points.size(), P.min_clearance_cells, P.shorten,
                           &c.shortened, &c.shorten_stats);
    if (s != ShortenStatus::kOk) {
      c.shortened.clear();  // scored and followed as the raw streamline
      continue;
    }
    c.shortened_metrics = path_metrics(g, c.shortened, sinkage);
  }
}

void GlobalPlanner::shorten_best(const PlanningGrid& g, const HapfParams& P,
                                 const SinkageModel& sinkage, GlobalPlan& out) {
  if (!P.shorten.enabled || out.best < 0) return;
  const CandidatePath& b = out.candidates[out.best];
  if (P.shorten.all_candidates && !b.shortened.empty()) {  // shortened before the choice
    out.shortened.assign(b.shortened.begin(), b.shortened.end());
    out.shortened_metrics = b.shortened_metrics;
    out.shorten_stats = b.shorten_stats;
    return;
  }
  const auto& pts = b.points;
  const ShortenStatus s = shortener_.shorten(g, pts.data(), pts.size(), P.min_clearance_cells,
                                             P.shorten, &out.shortened, &out.shorten_stats);
  if (s != ShortenStatus::kOk) {
    out.shortened.clear();  // path() falls back to the candidate itself
    return;
  }
  out.shortened_metrics = path_metrics(g, out.shortened, sinkage);
}

namespace {
// After a start escape: every path begins at the start point itself (then the escape cell's
// centre, where the plan began). Within the reserved capacity (reserve_plan: +2 points).
void prepend_start(const double start[2], GlobalPlan& out) {
  const std::array<double, 2> p{start[0], start[1]};
  for (auto& c : out.candidates) {
    if (!c.reached_goal) continue;
    c.points.insert(c.points.begin(), p);
    if (!c.shortened.empty()) c.shortened.insert(c.shortened.begin(), p);
  }
  if (!out.shortened.empty()) out.shortened.insert(out.shortened.begin(), p);
}
}  // namespace

void GlobalPlanner::plan(const PlanningGrid& g, const double start_pt[2], const double goal[2],
                         const HapfParams& P, const SinkageModel& sinkage, GlobalPlan* plan) {
  GlobalPlan& out = *plan;
  reset_plan(out);
  char buf[256];
  PlanStatus s = check_request(g, start_pt, goal, max_rows_, max_cols_, buf, sizeof buf);
  if (s != PlanStatus::kOk) return fail(out, s, buf);
  PlanCells e{g.row_of(start_pt[1]), g.col_of(start_pt[0]), g.row_of(goal[1]), g.col_of(goal[0])};
  s = check_cells(g, start_pt, e, P, out, buf, sizeof buf);
  if (s != PlanStatus::kOk) return fail(out, s, buf);
  // After a start escape the plan is made from the escape cell's centre.
  const double escape_centre[2] = {(e.sc + 0.5) * g.resolution_m, (e.sr + 0.5) * g.resolution_m};
  const double* start = out.escaped_m > 0 ? escape_centre : start_pt;
  if (e.sr == e.gr && e.sc == e.gc) {
    plan_direct(g, start, goal, sinkage, out);
    shorten_best(g, P, sinkage, out);
    if (out.escaped_m > 0) prepend_start(start_pt, out);
    return;
  }
  solve_potential(g, e, P, out);
  if (!std::isfinite(out.solve.relative_residual)) {
    std::snprintf(buf, sizeof buf, "Laplace solver produced a non-finite residual (broken input)");
    return fail(out, PlanStatus::kSolverFailed, buf);
  }
  // An unconverged field is still used: the tracers only need φ to decrease toward the goal, and
  // the grid-path fallback needs nothing of it for completeness.
  trace_headings(g, start, goal, e, P, sinkage, out);
  bool any = any_reached(out.candidates);
  // Fallback 1: steepest descent from the start cell centre itself.
  if (!any) any = trace_steepest_descent(g, start, goal, e, P, sinkage, out);
  // Fallback 2: the shortest grid path over the backbone (complete).
  if (!any) backbone_grid_path(g, start, goal, e, sinkage, out);
  mark_duplicates(out.candidates, g.resolution_m);
  shorten_candidates(g, P, sinkage, out);
  score_candidates(out.candidates, P.weights, &out.best);
  if (out.best < 0) {  // unreachable: the A* fallback is complete on the backbone
    std::snprintf(buf, sizeof buf, "internal error: no path on the start's component");
    return fail(out, PlanStatus::kSolverFailed, buf);
  }
  out.status = PlanStatus::kOk;
  shorten_best(g, P, sinkage, out);  // the last phase: the best candidate made shorter
  if (out.escaped_m > 0) prepend_start(start_pt, out);
}

}  // namespace polibot::planner
