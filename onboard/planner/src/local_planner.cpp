#include "polibot/planner/local_planner.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace polibot::planner {
using maps::kMaterialUnknown;
namespace {
inline int floor_div(double v, double res) { return static_cast<int>(std::floor(v / res)); }
inline int pmod(int a, int n) {
  const int m = a % n;
  return m < 0 ? m + n : m;
}
}  // namespace

LocalPlanner::LocalPlanner(const LocalPlannerParams& p, int max_path_points)
    : p_(p),
      n_(static_cast<int>(std::lround(p.window_m / p.resolution_m))),
      max_path_points_(max_path_points),
      slope_limit_(std::tan(p.alpha_rad)),
      solver_(std::max(3, n_), std::max(3, n_)) {
  if (n_ < 8) throw std::runtime_error("local planner: window_m / resolution_m must be >= 8 cells");
  if (max_path_points < 4) throw std::runtime_error("local planner: max_path_points must be >= 4");
  const size_t cells = static_cast<size_t>(n_) * n_;
  ring_height_.assign(cells, std::numeric_limits<float>::quiet_NaN());
  ring_seen_.assign(cells, 0);
  ring_phi_.assign(cells, 0.0);
  ring_phi_valid_.assign(cells, 0);
  grid_.rows = grid_.cols = n_;
  grid_.resolution_m = p.resolution_m;
  grid_.obstacle.assign(cells, 0);
  grid_.slx.assign(cells, 0.f);
  grid_.sly.assign(cells, 0.f);
  grid_.sl.assign(cells, 0.f);
  grid_.material.assign(cells, kMaterialUnknown);
  grid_.clearance.assign(cells, 0.f);
  type_.assign(cells, kCellFree);
  phi_.assign(cells, 0.0);
  phi_total_.assign(cells, 0.0);
  sources_.reserve(p.max_sources);
  blocks_ = (n_ + 3) / 4;
  block_used_.assign(static_cast<size_t>(blocks_) * blocks_, 0);
  for (auto* v : {&ring_row_, &ring_col_, &grow_, &gcol_, &ing_pc_, &ing_rc_}) v->assign(n_, 0);
  path_.reserve(max_path_points);
  trace_.reserve(max_path_points);
}

void LocalPlanner::set_global(const PlanningGrid* grid, const GlobalPlanner* planner,
                              const std::vector<std::array<double, 2>>* path, const double goal[2],
                              double phi_goal) {
  ggrid_ = grid;
  gplanner_ = planner;
  gpath_ = path;
  goal_[0] = goal[0];
  goal_[1] = goal[1];
  phi_goal_ = phi_goal;
  std::fill(ring_phi_valid_.begin(), ring_phi_valid_.end(), 0);
}

size_t LocalPlanner::ring_index(int wr, int wc) const {
  return static_cast<size_t>(pmod(wr, n_)) * n_ + pmod(wc, n_);
}

void LocalPlanner::reset_ring_cell(int wr, int wc) {
  const size_t i = ring_index(wr, wc);
  ring_height_[i] = std::numeric_limits<float>::quiet_NaN();
  ring_seen_[i] = 0;
  ring_phi_valid_[i] = 0;
}

void LocalPlanner::recenter(int wr0, int wc0) {
  if (placed_ && wr0 == r0_ && wc0 == c0_) return;
  if (!placed_ || std::abs(wr0 - r0_) >= n_ || std::abs(wc0 - c0_) >= n_) {
    for (int r = 0; r < n_; ++r)
      for (int c = 0; c < n_; ++c) reset_ring_cell(wr0 + r, wc0 + c);
  } else {
    // Only the world rows/cols that enter the window are reset; the rest stays in place.
    for (int r = 0; r < n_; ++r) {
      const int wr = wr0 + r;
      const bool row_new = wr < r0_ || wr >= r0_ + n_;
      for (int c = 0; c < n_; ++c) {
        const int wc = wc0 + c;
        if (row_new || wc < c0_ || wc >= c0_ + n_) reset_ring_cell(wr, wc);
      }
    }
  }
  r0_ = wr0;
  c0_ = wc0;
  placed_ = true;
  ++shifts_;
}

void LocalPlanner::place(double x, double y) {
  if (!std::isfinite(x) || !std::isfinite(y)) return;
  recenter(floor_div(y, p_.resolution_m) - n_ / 2, floor_div(x, p_.resolution_m) - n_ / 2);
}

void LocalPlanner::ingest_patch(const TerrainPatchView& pt) {
  if (!placed_ || pt.height_m == nullptr || pt.resolution_m <= 0) return;
  const double res = p_.resolution_m;
  // For each window cell inside the patch, the nearest patch cell.
  const double x_lo = pt.origin_x_m - 0.5 * pt.resolution_m,
               y_lo = pt.origin_y_m - 0.5 * pt.resolution_m;
  const int c_first = std::max(c0_, floor_div(x_lo, res)),
            r_first = std::max(r0_, floor_div(y_lo, res));
  const int c_last = std::min(c0_ + n_ - 1, floor_div(x_lo + pt.cols * pt.resolution_m, res));
  const int r_last = std::min(r0_ + n_ - 1, floor_div(y_lo + pt.rows * pt.resolution_m, res));
  if (r_first > r_last || c_first > c_last) return;
  // Nearest patch column / row and ring offset, once per window column / row.
  for (int wc = c_first; wc <= c_last; ++wc) {
    const double x = (wc + 0.5) * res;
    const int pc = static_cast<int>(std::lround((x - pt.origin_x_m) / pt.resolution_m));
    ing_pc_[wc - c_first] = (pc < 0 || pc >= pt.cols) ? -1 : pc;
    ing_rc_[wc - c_first] = pmod(wc, n_);
  }
  for (int wr = r_first; wr <= r_last; ++wr) {
    const double y = (wr + 0.5) * res;
    const int pr = static_cast<int>(std::lround((y - pt.origin_y_m) / pt.resolution_m));
    if (pr < 0 || pr >= pt.rows) continue;
    const float* src = pt.height_m + static_cast<size_t>(pr) * pt.row_stride;
    const size_t ring_r = static_cast<size_t>(pmod(wr, n_)) * n_;
    for (int k = 0; k <= c_last - c_first; ++k) {
      const int pc = ing_pc_[k];
      if (pc < 0) continue;
      const float h = src[pc];
      if (!std::isfinite(h) || h == pt.unknown_height) continue;
      const size_t i = ring_r + ing_rc_[k];
      ring_height_[i] = h;
      ring_seen_[i] = 1;
    }
  }
}

bool LocalPlanner::global_obstacle_at(double x, double y) const {
  if (!ggrid_ || !ggrid_->contains(x, y)) return true;
  return ggrid_->obstacle[ggrid_->index(ggrid_->row_of(y), ggrid_->col_of(x))] != 0;
}

double LocalPlanner::global_phi_at(double x, double y, bool* ok) const {
  double v = 0;
  *ok = gplanner_ && ggrid_ && gplanner_->sample_phi(*ggrid_, x, y, &v);
  return *ok ? v : 0.0;
}

void LocalPlanner::chamfer_clearance() {
  // Two-pass chamfer distance (cells, 1 and √2): allocation-free stand-in for the exact transform.
  // Each row first takes the previous row's three candidates (no dependence along the row, so it
  // vectorizes), then the one running dependence along the row.
  float* d = grid_.clearance.data();
  const uint8_t* obs = grid_.obstacle.data();
  const int n = n_;
  const float big = 1e6f;
  const float a = 1.0f, b = 1.41421356f;
  for (int i = 0; i < n * n; ++i) d[i] = obs[i] ? 0.f : big;
  for (int r = 0; r < n; ++r) {
    float* row = d + static_cast<size_t>(r) * n;
    if (r > 0) {
      const float* up = row - n;
      row[0] = std::min(row[0], std::min(up[0] + a, up[1] + b));
      for (int c = 1; c < n - 1; ++c)
        row[c] = std::min(row[c], std::min(up[c] + a, std::min(up[c - 1], up[c + 1]) + b));
      row[n - 1] = std::min(row[n - 1], std::min(up[n - 1] + a, up[n - 2] + b));
    }
    for (int c = 1; c < n; ++c) row[c] = std::min(row[c], row[c - 1] + a);
  }
  for (int r = n - 1; r >= 0; --r) {
    float* row = d + static_cast<size_t>(r) * n;
    if (r + 1 < n) {
      const float* dn = row + n;
      row[0] = std::min(row[0], std::min(dn[0] + a, dn[1] + b));
      for (int c = 1; c < n - 1; ++c)
        row[c] = std::min(row[c], std::min(dn[c] + a, std::min(dn[c - 1], dn[c + 1]) + b));
      row[n - 1] = std::min(row[n - 1], std::min(dn[n - 1] + a, dn[n - 2] + b));
    }
    for (int c = n - 2; c >= 0; --c) row[c] = std::min(row[c], row[c + 1] + a);
  }
}

// One cycle, in the order of the header's steps: index the window, 1. obstacles, 2. Laplace,
// 3. sources and sink, 4. the local path.
LocalCycleResult LocalPlanner::cycle(double x, double y) {
  LocalCycleResult out;
  path_.clear();
  if (!ggrid_ || !gplanner_ || !std::isfinite(x) || !std::isfinite(y)) return out;
  const double res = p_.resolution_m;
  recenter(floor_div(y, res) - n_ / 2, floor_div(x, res) - n_ / 2);
  index_window();
  mark_obstacles(out);
  // Keep the rover's own cell open (it is where we are; a false positive must not trap us).
  const int rr = floor_div(y, res) - r0_, rc = floor_div(x, res) - c0_;
  grid_.obstacle[grid_.index(rr, rc)] = 0;
  chamfer_clearance();
  set_up_laplace();
  solve_window(out);
  const double grad_ref = gradient_at(rr, rc);
  place_sink(x, y, out);
  superpose_local(out, grad_ref);
  trace_local_path(x, y, out);
  return out;
}

void LocalPlanner::index_window() {
  // Ring and global-grid indices once per logical row and column (no modulo or floor per cell).
  const double res = p_.resolution_m;
  for (int i = 0; i < n_; ++i) {
    ring_row_[i] = static_cast<int32_t>(pmod(r0_ + i, n_) * n_);
    ring_col_[i] = static_cast<int32_t>(pmod(c0_ + i, n_));
    const double wy = (r0_ + i + 0.5) * res, wx = (c0_ + i + 0.5) * res;
    const bool yin = wy >= 0 && wy < ggrid_->rows * ggrid_->resolution_m;
    const bool xin = wx >= 0 && wx < ggrid_->cols * ggrid_->resolution_m;
    grow_[i] = yin ? ggrid_->row_of(wy) : -1;
    gcol_[i] = xin ? ggrid_->col_of(wx) : -1;
  }
}

bool LocalPlanner::perceived_obstacle(int r, int c, size_t li) {
  // Slope (Eq. 3.44) of a perceived cell from its perceived 4-neighbours: central difference where
  // both are seen, one-sided where one is, 0 where none is; obstacle by Eq. 3.47.
  const double res = p_.resolution_m;
  const uint8_t* seen = ring_seen_.data();
  const float* hgt = ring_height_.data();
  const int32_t rr0 = ring_row_[r];
  const int32_t rd = r > 0 ? ring_row_[r - 1] : -1, ru = r + 1 < n_ ? ring_row_[r + 1] : -1;
  const int32_t cc = ring_col_[c];
  const float h = hgt[static_cast<size_t>(rr0) + cc];
  const int32_t cl = c > 0 ? ring_col_[c - 1] : -1, cr = c + 1 < n_ ? ring_col_[c + 1] : -1;
  const bool L = cl >= 0 && seen[rr0 + cl], R = cr >= 0 && seen[rr0 + cr];
  const bool D = rd >= 0 && seen[rd + cc], U = ru >= 0 && seen[ru + cc];
  const float hl = L ? hgt[rr0 + cl] : 0.f, hr = R ? hgt[rr0 + cr] : 0.f;
  const float hd = D ? hgt[rd + cc] : 0.f, hu = U ? hgt[ru + cc] : 0.f;
  const double gx = (L && R) ? (hr - hl) / (2 * res)
                    : R      ? (hr - h) / res
                    : L      ? (h - hl) / res
                             : 0.0;
  const double gy = (D && U) ? (hu - hd) / (2 * res)
                    : U      ? (hu - h) / res
                    : D      ? (h - hd) / res
                             : 0.0;
  grid_.slx[li] = static_cast<float>(gx);
  grid_.sly[li] = static_cast<float>(gy);
  grid_.sl[li] = static_cast<float>(std::sqrt(gx * gx + gy * gy));  // Eq. 3.44
  return grid_.sl[li] > slope_limit_;                               // Eq. 3.47
}

void LocalPlanner::mark_obstacles(LocalCycleResult& out) {
  // 1. obstacles: slope rule on perceived heights, global map elsewhere.
  const double res = p_.resolution_m;
  const int gcols = ggrid_->cols;
  out.new_obstacle_cells = 0;
  sources_.clear();
  std::fill(block_used_.begin(), block_used_.end(), 0);
  const uint8_t* seen = ring_seen_.data();
  const uint8_t* gobs = ggrid_->obstacle.data();
  for (int r = 0; r < n_; ++r) {
    const int gr = grow_[r];
    for (int c = 0; c < n_; ++c) {
      const size_t li = static_cast<size_t>(r) * n_ + c;
      const int gc = gcol_[c];
      const bool inside = gr >= 0 && gc >= 0;  // on the global map
      const bool g_obs = !inside || gobs[static_cast<size_t>(gr) * gcols + gc] != 0;
      uint8_t obs;
      if (seen[static_cast<size_t>(ring_row_[r]) + ring_col_[c]]) {
        obs = perceived_obstacle(r, c, li) ? 1 : 0;
        // Off the global map stays an obstacle whatever was perceived, so does a masked cell.
        if (!inside || (terrain_mask_ && (*terrain_mask_)[static_cast<size_t>(gr) * gcols + gc]))
          obs = 1;
      } else {
        grid_.slx[li] = grid_.sly[li] = grid_.sl[li] = 0.f;
        obs = g_obs ? 1 : 0;
      }
      grid_.obstacle[li] = obs;
      if (obs && !g_obs) {
        ++out.new_obstacle_cells;
        // One provisional source per 4x4-cell block (1 m at 0.25 m) of new obstacles.
        const size_t b = static_cast<size_t>(r / 4) * blocks_ + c / 4;
        if (!block_used_[b] && static_cast<int>(sources_.size()) < p_.max_sources) {
          block_used_[b] = 1;
          sources_.push_back({(c0_ + c + 0.5) * res, (r0_ + r + 0.5) * res});
        }
      }
    }
  }
  out.n_sources = static_cast<int>(sources_.size());
}

void LocalPlanner::set_up_laplace() {
  // 2. Laplace on the window: Dirichlet border from the global field, goal inside; free cells
  // warm-started from the previous cycle's field, else from the global field.
  const double res = p_.resolution_m;
  for (int r = 0; r < n_; ++r)
    for (int c = 0; c < n_; ++c) {
      const size_t li = grid_.index(r, c);
      const size_t ri = static_cast<size_t>(ring_row_[r]) + ring_col_[c];
      const double wx = (c0_ + c + 0.5) * res, wy = (r0_ + r + 0.5) * res;
      if (grid_.obstacle[li]) {
        type_[li] = kCellObstacle;
        phi_[li] = 0;
        continue;
      }
      const bool border = r == 0 || c == 0 || r == n_ - 1 || c == n_ - 1;
      if (border) {
        bool ok;
        const double v = global_phi_at(wx, wy, &ok);
        type_[li] = ok ? kCellDirichlet : kCellObstacle;
        phi_[li] = v;
        continue;
      }
      type_[li] = kCellFree;
      if (ring_phi_valid_[ri]) {
        phi_[li] = ring_phi_[ri];
      } else {
        bool ok;
        phi_[li] = global_phi_at(wx, wy, &ok);
      }
    }
  const int gr = floor_div(goal_[1], res) - r0_, gc = floor_div(goal_[0], res) - c0_;
  if (gr >= 0 && gc >= 0 && gr < n_ && gc < n_ && !grid_.obstacle[grid_.index(gr, gc)]) {
    type_[grid_.index(gr, gc)] = kCellDirichlet;
    phi_[grid_.index(gr, gc)] = phi_goal_;
  }
}

void LocalPlanner::solve_window(LocalCycleResult& out) {
  LaplaceSettings st;
  st.tolerance = p_.tolerance;
  st.max_iterations = p_.max_iterations;
  st.max_levels = p_.solver_levels;
  st.smoothing_sweeps = p_.smoothing_sweeps;
  const SolveStats ss = solver_.solve(n_, n_, type_.data(), phi_.data(), st);
  out.iterations = ss.iterations;
  out.relative_residual = ss.relative_residual;
  // The field is kept per world cell: the next cycle's warm start.
  for (int r = 0; r < n_; ++r)
    for (int c = 0; c < n_; ++c) {
      const size_t li = grid_.index(r, c), ri = static_cast<size_t>(ring_row_[r]) + ring_col_[c];
      const bool valid = type_[li] == kCellFree && solver_.reached(r, c);
      ring_phi_[ri] = phi_[li];
      ring_phi_valid_[ri] = valid ? 1 : 0;
    }
}

double LocalPlanner::gradient_at(int r, int c) const {
  // |∇φ| at window cell (r, c) by central differences (obstacle / outside neighbours take φ(r, c)):
  // the scale of the provisional sources and sink (Eq. 3.77).
  const double pc = phi_[grid_.index(r, c)];
  auto at = [&](int a, int b) {
    return (a < 0 || b < 0 || a >= n_ || b >= n_ || grid_.obstacle[grid_.index(a, b)])
               ? pc
               : phi_[grid_.index(a, b)];
  };
  const double g =
      std::hypot(at(r, c + 1) - at(r, c - 1), at(r + 1, c) - at(r - 1, c)) / (2 * p_.resolution_m);
  return g > 0 ? g : 1e-6;
}

void LocalPlanner::place_sink(double x, double y, LocalCycleResult& out) const {
  // Deviation from the global path; beyond deviation_m a sink lookahead_m ahead along it.
  if (!gpath_ || gpath_->empty()) return;
  double best_d2 = std::numeric_limits<double>::infinity();
  size_t best_i = 0;
  for (size_t i = 0; i < gpath_->size(); ++i) {
    const double dx = (*gpath_)[i][0] - x, dy = (*gpath_)[i][1] - y;
    if (dx * dx + dy * dy < best_d2) {
      best_d2 = dx * dx + dy * dy;
      best_i = i;
    }
  }
  out.deviation_m = std::sqrt(best_d2);
  if (out.deviation_m <= p_.deviation_m) return;
  double acc = 0;
  size_t j = best_i;
  while (j + 1 < gpath_->size() && acc < p_.lookahead_m) {
    acc += std::hypot((*gpath_)[j + 1][0] - (*gpath_)[j][0], (*gpath_)[j + 1][1] - (*gpath_)[j][1]);
    ++j;
  }
  out.sink_active = true;
  out.sink_m[0] = (*gpath_)[j][0];
  out.sink_m[1] = (*gpath_)[j][1];
}

void LocalPlanner::add_local(double sx, double sy, double nu, double d0) {
  const double res = p_.resolution_m;
  const int k = static_cast<int>(std::ceil(d0 / res));
  const int sc = floor_div(sx, res) - c0_, sr = floor_div(sy, res) - r0_;
  for (int r = std::max(0, sr - k); r <= std::min(n_ - 1, sr + k); ++r)
    for (int c = std::max(0, sc - k); c <= std::min(n_ - 1, sc + k); ++c) {
      const double d =
          std::max(0.5 * res, std::hypot((c0_ + c + 0.5) * res - sx, (r0_ + r + 0.5) * res - sy));
      if (d < d0) phi_total_[grid_.index(r, c)] += nu * std::log(d0 / d);  // Eq. 3.77
    }
}

void LocalPlanner::superpose_local(const LocalCycleResult& out, double grad_ref) {
  // 3. provisional sources and sink (Eq. 3.77), scaled by the field's gradient at the rover.
  std::copy(phi_.begin(), phi_.end(), phi_total_.begin());
  for (const auto& s : sources_)
    add_local(s[0], s[1], p_.source_strength * grad_ref * p_.source_d0_m, p_.source_d0_m);
  if (out.sink_active)
    add_local(out.sink_m[0], out.sink_m[1], -p_.sink_strength * grad_ref * p_.sink_d0_m,
              p_.sink_d0_m);
}

void LocalPlanner::trace_local_path(double x, double y, LocalCycleResult& out) {
  // 4. the local path: the streamline of -∇(φ + Σ φ_local) from the rover.
  const double res = p_.resolution_m;
  const double lx = x - c0_ * res, ly = y - r0_ * res;  // rover in window frame
  const double goal_w[2] = {goal_[0] - c0_ * res, goal_[1] - r0_ * res};
  const int max_pts =
      std::min(max_path_points_, static_cast<int>(p_.path_length_m / (0.5 * res)) + 2);
  trace_streamline(grid_, phi_total_.data(), lx, ly, goal_w, res, 0.5, 1.0, max_pts, &trace_);
  for (const auto& q : trace_) path_.push_back({q[0] + c0_ * res, q[1] + r0_ * res});
  out.ok = path_.size() >= 2;
}

}  // namespace polibot::planner
