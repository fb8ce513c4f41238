#include "polibot/planner/path_shortening.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace polibot::planner {
namespace {

using P2 = std::array<double, 2>;
constexpr double kHalfDiag = 0.70710678118654757;  // cell centre to corner
constexpr double kEps = 1e-9;
constexpr double kRelaxSpacingCells = 2.0;  // corner spacing for the relaxation

// Every cell the segment (cell units, x = col, y = row) touches, start cell first: a DDA over the
// cell boundaries; at an exact corner crossing both side cells are visited too. visit(r, c)
// returns false to stop; returns false when stopped.
template <class F>
bool supercover(double x0, double y0, double x1, double y1, F&& visit) {
  int c = static_cast<int>(std::floor(x0)), r = static_cast<int>(std::floor(y0));
  const int c1 = static_cast<int>(std::floor(x1)), r1 = static_cast<int>(std::floor(y1));
  const double dx = x1 - x0, dy = y1 - y0;
  const int sx = dx > 0 ? 1 : (dx < 0 ? -1 : 0), sy = dy > 0 ? 1 : (dy < 0 ? -1 : 0);
  const double inf = std::numeric_limits<double>::infinity();
  const double tdx = sx ? 1.0 / std::fabs(dx) : inf, tdy = sy ? 1.0 / std::fabs(dy) : inf;
  double tmx = sx ? (sx > 0 ? c + 1 - x0 : x0 - c) * tdx : inf;
  double tmy = sy ? (sy > 0 ? r + 1 - y0 : y0 - r) * tdy : inf;
  if (!visit(r, c)) return false;
  int steps = std::abs(c1 - c) + std::abs(r1 - r);
  while (steps > 0) {
    if (sx && sy && std::fabs(tmx - tmy) <= 1e-12) {  // through a corner: both side cells
      if (!visit(r, c + sx) || !visit(r + sy, c)) return false;
      c += sx;
      r += sy;
      tmx += tdx;
      tmy += tdy;
      steps -= 2;
    } else if (tmx < tmy) {
      c += sx;
      tmx += tdx;
      --steps;
    } else {
      r += sy;
      tmy += tdy;
      --steps;
    }
    if (!visit(r, c)) return false;
  }
  if (r != r1 || c != c1) return visit(r1, c1);  // rounding at the very end: the end cell too
  return true;
}

double point_segment_distance(double px, double py, double x0, double y0, double x1, double y1) {
  const double dx = x1 - x0, dy = y1 - y0, l2 = dx * dx + dy * dy;
  double t = l2 > 0 ? ((px - x0) * dx + (py - y0) * dy) / l2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  return std::hypot(px - (x0 + t * dx), py - (y0 + t * dy));
}

// Exact smallest distance from the segment (cell units) to an obstacle centre, capped at cap.
// A cell of the segment is searched only if its centre's clearance (the distance transform)
// allows an obstacle closer than the best so far to any point of the cell. stop_below: return as
// soon as the distance is below it (a failed check). *free = no obstacle cell, on the map.
double clearance_scan(const PlanningGrid& g, const P2& a, const P2& b, double cap,
                      double stop_below, bool stop_when_blocked, bool* free) {
  double best = cap;
  bool fr = true;
  supercover(a[0], a[1], b[0], b[1], [&](int r, int c) {
    if (g.blocked(r, c)) {
      fr = false;
      if (stop_when_blocked) return false;
      if (!g.in_bounds(r, c)) return true;
    }
    const double dc = g.clearance[g.index(r, c)];
    if (dc - kHalfDiag >= best) return true;
    const int k = static_cast<int>(std::ceil(std::min(best, dc + kHalfDiag) + kHalfDiag));
    for (int rr = std::max(0, r - k); rr <= std::min(g.rows - 1, r + k); ++rr)
      for (int cc = std::max(0, c - k); cc <= std::min(g.cols - 1, c + k); ++cc) {
        if (!g.obstacle[g.index(rr, cc)]) continue;
        best = std::min(best, point_segment_distance(cc + 0.5, rr + 0.5, a[0], a[1], b[0], b[1]));
      }
    return best >= stop_below;
  });
  if (free) *free = fr;
  return best;
}

constexpr TerrainCap kAnyTerrain{std::numeric_limits<double>::infinity(), 1 << 20};

int material_rank(int8_t m) { return m < 0 ? 0 : m; }  // unknown: paved (as the costs treat it)

TerrainCap widest(const TerrainCap& x, const TerrainCap& y) {
  return {std::max(x.slope, y.slope), std::max(x.material, y.material)};
}

// The terrain the segment's cells (supercover, on the map) have: largest Sl and material rank.
TerrainCap terrain_of(const PlanningGrid& g, const P2& a, const P2& b) {
  const size_t n = g.obstacle.size();
  const bool has_sl = g.sl.size() == n, has_mat = g.material.size() == n;
  TerrainCap t{0.0, 0};
  supercover(a[0], a[1], b[0], b[1], [&](int r, int c) {
    if (!g.in_bounds(r, c)) return true;
    const size_t k = g.index(r, c);
    if (has_sl) t.slope = std::max(t.slope, static_cast<double>(g.sl[k]));
    if (has_mat) t.material = std::max(t.material, material_rank(g.material[k]));
    return true;
  });
  return t;
}

// Every cell of the segment within the cap (cells off the map are the clearance scan's concern).
bool terrain_within(const PlanningGrid& g, const P2& a, const P2& b, const TerrainCap& cap) {
  if (std::isinf(cap.slope) && cap.material >= kAnyTerrain.material) return true;
  const size_t n = g.obstacle.size();
  const bool has_sl = g.sl.size() == n, has_mat = g.material.size() == n;
  return supercover(a[0], a[1], b[0], b[1], [&](int r, int c) {
    if (!g.in_bounds(r, c)) return true;
    const size_t k = g.index(r, c);
    if (has_sl && static_cast<double>(g.sl[k]) > cap.slope) return false;
    return !(has_mat && material_rank(g.material[k]) > cap.material);
  });
}

// The acceptance test of every output segment (cell units): clearance, then terrain hold.
bool acceptable(const PlanningGrid& g, const P2& a, const P2& b, double need, const TerrainCap& cap,
                int* checks) {
  ++*checks;
  bool fr = true;
  const double d = clearance_scan(g, a, b, std::max(need, 0.0), need - kEps, true, &fr);
  return fr && d >= need - kEps && terrain_within(g, a, b, cap);
}

double len_cells(const P2& a, const P2& b) { return std::hypot(b[0] - a[0], b[1] - a[1]); }

bool grid_ok(const PlanningGrid& g) {
  const size_t n = static_cast<size_t>(std::max(0, g.rows)) * std::max(0, g.cols);
  return g.rows > 0 && g.cols > 0 && std::isfinite(g.resolution_m) && g.resolution_m > 0 &&
         g.obstacle.size() == n && g.clearance.size() == n;
}

}  // namespace

const char* shorten_status_name(ShortenStatus s) {
  switch (s) {
    case ShortenStatus::kOk:
      return "OK";
    case ShortenStatus::kTooFewPoints:
      return "TOO_FEW_POINTS";
    case ShortenStatus::kNonFinite:
      return "NON_FINITE_POINT";
    case ShortenStatus::kOffMap:
      return "POINT_OFF_MAP";
    case ShortenStatus::kBadArgument:
      return "BAD_ARGUMENT";
  }
  return "?";
}

double segment_clearance_cells(const PlanningGrid& g, const P2& a_m, const P2& b_m, double cap,
                               bool* free) {
  if (!grid_ok(g)) {
    if (free) *free = false;
    return 0.0;
  }
  const double res = g.resolution_m;
  const P2 a{a_m[0] / res, a_m[1] / res}, b{b_m[0] / res, b_m[1] / res};
  return clearance_scan(g, a, b, std::clamp(cap, 0.0, kClearanceCapCells), -1.0, false, free);
}

double polyline_min_clearance_cells(const PlanningGrid& g, const std::vector<P2>& pts) {
  if (pts.empty()) return kClearanceCapCells;
  if (pts.size() == 1) return segment_clearance_cells(g, pts[0], pts[0]);
  double m = kClearanceCapCells;
  for (size_t i = 0; i + 1 < pts.size(); ++i)
    m = std::min(m, segment_clearance_cells(g, pts[i], pts[i + 1], m));
  return m;
}

double polyline_length_m(const std::vector<P2>& p) {
  double l = 0;
  for (size_t i = 0; i + 1 < p.size(); ++i)
    l += std::hypot(p[i + 1][0] - p[i][0], p[i + 1][1] - p[i][1]);
  return l;
}

void PathShortener::reserve(size_t max_points) {
  seg_clear_.reserve(max_points);
  seg_cap_.reserve(max_points);
  v_.reserve(max_points);
  w_.reserve(max_points);
}

// Step 2: each corner pulled toward its neighbours' chord (removed when the chord is acceptable).
bool PathShortener::relax_pass(const PlanningGrid& g, ShortenStats& st) {
  bool moved = false;
  size_t k = 1;
  while (k + 1 < v_.size()) {
    Vertex& A = v_[k - 1];
    Vertex& P = v_[k];
    const Vertex& B = v_[k + 1];
    if (A.frozen || P.frozen) {
      ++k;
      continue;
    }
    const double nm = std::min(A.need, P.need);
    const TerrainCap cm = widest(A.cap, P.cap);
    if (acceptable(g, A.p, B.p, nm, cm, &st.segment_checks)) {
      A.need = nm;
      A.cap = cm;
      v_.erase(v_.begin() + static_cast<std::ptrdiff_t>(k));  // no allocation
      moved = true;
      continue;
    }
    // Projection of P onto the chord A-B (clamped): |A-p|+|p-B| is convex along P -> q with its
    // minimum at q, so it decreases monotonically; the largest acceptable t by bisection.
    const double dx = B.p[0] - A.p[0], dy = B.p[1] - A.p[1], l2 = dx * dx + dy * dy;
    double t = l2 > 0 ? ((P.p[0] - A.p[0]) * dx + (P.p[1] - A.p[1]) * dy) / l2 : 0.0;
    t = std::clamp(t, 0.0, 1.0);
    const P2 q{A.p[0] + t * dx, A.p[1] + t * dy};
    const double d = len_cells(P.p, q);
    if (d > 1e-3) {
      double lo = 0, hi = 1;
      for (int it = 0; it < 8; ++it) {
        const double s = 0.5 * (lo + hi);
        const P2 p{P.p[0] + s * (q[0] - P.p[0]), P.p[1] + s * (q[1] - P.p[1])};
        if (acceptable(g, A.p, p, A.need, A.cap, &st.segment_checks) &&
            acceptable(g, p, B.p, P.need, P.cap, &st.segment_checks))
          lo = s;
        else
          hi = s;
      }
      if (lo * d > 1e-3) {
        P.p = {P.p[0] + lo * (q[0] - P.p[0]), P.p[1] + lo * (q[1] - P.p[1])};
        moved = true;
        ++k;
        continue;
      }
    }
    // Stuck against an obstacle's clearance: slide P along one of its own segments (the part
    // kept is acceptable already; the triangle inequality makes the path shorter).
    for (int side = 0; side < 2; ++side) {
      const Vertex& T = side ? B : A;
      const double dt = len_cells(P.p, T.p);
      if (dt <= 2e-3) continue;
      double lo = 0, hi = 0.5;
      for (int it = 0; it < 8; ++it) {
        const double s = 0.5 * (lo + hi);
        const P2 p{P.p[0] + s * (T.p[0] - P.p[0]), P.p[1] + s * (T.p[1] - P.p[1])};
        const bool fine = side ? acceptable(g, A.p, p, A.need, A.cap, &st.segment_checks)
                               : acceptable(g, p, B.p, P.need, P.cap, &st.segment_checks);
        if (fine)
          lo = s;
        else
          hi = s;
      }
      if (lo * dt > 1e-3) {
        P.p = {P.p[0] + lo * (T.p[0] - P.p[0]), P.p[1] + lo * (T.p[1] - P.p[1])};
        moved = true;
        break;
      }
    }
    ++k;
  }
  return moved;
}

// Corners inserted on the segments (equal parts <= kRelaxSpacingCells) while at most cap vertices.
// A part of an acceptable segment is acceptable (same need): no check needed.
void PathShortener::subdivide(size_t cap) {
  const size_t m = v_.size();
  size_t extra = 0;
  for (size_t k = 0; k + 1 < m; ++k)
    if (!v_[k].frozen)
      extra +=
          static_cast<size_t>(std::ceil(len_cells(v_[k].p, v_[k + 1].p) / kRelaxSpacingCells)) - 1;
  if (m + extra > cap) return;
  w_.clear();
  for (size_t k = 0; k + 1 < m; ++k) {
    w_.push_back(v_[k]);
    if (v_[k].frozen) continue;
    const P2& a = v_[k].p;
    const P2& b = v_[k + 1].p;
    const int parts =
        std::max(1, static_cast<int>(std::ceil(len_cells(a, b) / kRelaxSpacingCells)));
    for (int q = 1; q < parts; ++q) {
      const double s = static_cast<double>(q) / parts;
      w_.push_back(
          {{a[0] + s * (b[0] - a[0]), a[1] + s * (b[1] - a[1])}, v_[k].need, false, v_[k].cap});
    }
  }
  w_.push_back(v_[m - 1]);
  v_.swap(w_);
}

// Step 3: Chaikin corner cutting, checked; at most cap vertices.
void PathShortener::chaikin_pass(const PlanningGrid& g, size_t cap, ShortenStats& st) {
  const size_t m = v_.size();
  w_.clear();
  w_.push_back(v_[0]);
  for (size_t k = 1; k + 1 < m; ++k) {
    const Vertex& A = v_[k - 1];
    const Vertex& P = v_[k];
    const Vertex& B = v_[k + 1];
    bool cut = false;
    // Room for the cut and every remaining vertex.
    if (!A.frozen && !P.frozen && w_.size() + 2 + (m - k) <= cap) {
      const double nm = std::min(A.need, P.need);
      const TerrainCap cm = widest(A.cap, P.cap);
      for (const double f : {0.25, 0.125}) {
        const P2 a{P.p[0] + f * (A.p[0] - P.p[0]), P.p[1] + f * (A.p[1] - P.p[1])};
        const P2 b{P.p[0] + f * (B.p[0] - P.p[0]), P.p[1] + f * (B.p[1] - P.p[1])};
        if (!acceptable(g, a, b, nm, cm, &st.segment_checks)) continue;
        w_.push_back({a, nm, false, cm});         // a-b: the new segment
        w_.push_back({b, P.need, false, P.cap});  // b-...: part of P-B
        cut = true;
        break;
      }
    }
    if (!cut) w_.push_back(P);
  }
  w_.push_back(v_[m - 1]);
  v_.swap(w_);
}

namespace {

ShortenStatus check_input(const PlanningGrid& g, const P2* pts, size_t n, double min_clear,
                          const ShortenParams& prm) {
  if (!grid_ok(g) || !std::isfinite(min_clear) || min_clear < 0 || prm.relax_passes < 0 ||
      prm.smoothing_passes < 0 || !std::isfinite(prm.resample_cells) || prm.resample_cells < 0 ||
      !std::isfinite(prm.min_clearance_m) || prm.min_clearance_m < 0 || (n > 0 && pts == nullptr))
    return ShortenStatus::kBadArgument;
  for (size_t i = 0; i < n; ++i)
    if (!std::isfinite(pts[i][0]) || !std::isfinite(pts[i][1])) return ShortenStatus::kNonFinite;
  for (size_t i = 0; i < n; ++i)
    if (!g.contains(pts[i][0], pts[i][1])) return ShortenStatus::kOffMap;
  return n < 2 ? ShortenStatus::kTooFewPoints : ShortenStatus::kOk;
}

}  // namespace

// Input segments: exact clearance (capped at max(rule, smallest so far): larger values change
// neither need term), < 0 where the segment itself touches an obstacle cell or leaves the map.
double PathShortener::measure_input(const PlanningGrid& g, const P2* pts, size_t n,
                                    double min_clear, bool hold_terrain, ShortenStats& st) {
  const double res = g.resolution_m;
  seg_clear_.clear();
  seg_cap_.clear();
  double c_in = kClearanceCapCells;
  for (size_t i = 0; i + 1 < n; ++i) {
    bool fr = true;
    const double cap = std::min(kClearanceCapCells, std::max(min_clear, c_in));
    const P2 a{pts[i][0] / res, pts[i][1] / res}, b{pts[i + 1][0] / res, pts[i + 1][1] / res};
    const double c = clearance_scan(g, a, b, cap, -1.0, false, &fr);
    c_in = std::min(c_in, c);
    seg_clear_.push_back(fr ? c : -1.0);
    seg_cap_.push_back(hold_terrain ? terrain_of(g, a, b) : kAnyTerrain);
    st.length_in_m += std::hypot(pts[i + 1][0] - pts[i][0], pts[i + 1][1] - pts[i][1]);
  }
  st.clearance_in_cells = c_in;
  return c_in;
}

// Step 1: greedy string pulling over the input indices into v_.
void PathShortener::pull(const PlanningGrid& g, const P2* pts, size_t n, double min_clear,
                         double c_in, bool keep_c_in, ShortenStats& st) {
  const double res = g.resolution_m;
  auto cells = [res](const P2& p) { return P2{p[0] / res, p[1] / res}; };
  v_.clear();
  const size_t last = n - 1;
  size_t i = 0;
  // Segments a..b-1 replaced: the clearance need and the terrain cap of the replacing segment.
  auto need_of = [&](size_t a, size_t b, double* need, TerrainCap* cap) {
    double m = std::numeric_limits<double>::infinity();
    *cap = {0.0, 0};
    for (size_t k = a; k < b; ++k) {
      if (seg_clear_[k] < 0) return false;
      m = std::min(m, seg_clear_[k]);
      *cap = widest(*cap, seg_cap_[k]);
    }
    *need = keep_c_in ? std::max(c_in, std::min(min_clear, m)) : std::min(min_clear, m);
    return true;
  };
  auto ok = [&](size_t j, double* need, TerrainCap* cap) {
    return need_of(i, j, need, cap) &&
           acceptable(g, cells(pts[i]), cells(pts[j]), *need, *cap, &st.segment_checks);
  };
  while (i < last) {
    if (seg_clear_[i] < 0) {  // a foreign segment that violates the rule: kept as it is
      v_.push_back({cells(pts[i]), -1.0, true, kAnyTerrain});
      ++i;
      continue;
    }
    size_t good = i + 1, bad = last + 1, step = 2;
    double good_need = 0, nd = 0;
    TerrainCap good_cap{0.0, 0}, cap{0.0, 0};
    need_of(i, i + 1, &good_need, &good_cap);
    while (good < last) {  // doubling: the farthest visible i + 2^k, then bisection
      const size_t j = std::min(last, i + step);
      if (!ok(j, &nd, &cap)) {
        bad = j;
        break;
      }
      good = j;
      good_need = nd;
      good_cap = cap;
      step *= 2;
    }
    while (bad != last + 1 && bad - good > 1) {
      const size_t mid = good + (bad - good) / 2;
      if (ok(mid, &nd, &cap)) {
        good = mid;
        good_need = nd;
        good_cap = cap;
      } else {
        bad = mid;
      }
    }
    v_.push_back({cells(pts[i]), good_need, false, good_cap});
    i = good;
  }
  v_.push_back({cells(pts[last]), 0.0, true, kAnyTerrain});
  st.pulled_vertices = static_cast<int>(v_.size());
}

// Steps 2 and 3: relaxation on corners <= kRelaxSpacingCells apart (so that a path wrapping an
// obstacle's clearance disk can bend around it in several corners), the chord test removing the
// ones that end up unneeded; then the checked Chaikin passes, each but the last relaxed again. At
// most cap vertices (the output fits the input's room).
void PathShortener::refine(const PlanningGrid& g, size_t cap, const ShortenParams& prm,
                           ShortenStats& st) {
  if (prm.relax_passes > 0) {
    subdivide(cap);
    for (int p = 0; p < prm.relax_passes; ++p)
      if (!relax_pass(g, st)) break;
  }
  for (int p = 0; p < prm.smoothing_passes && v_.size() < cap; ++p) {
    chaikin_pass(g, cap, st);
    if (p + 1 == prm.smoothing_passes) break;   // the last cuts stay (rounded corners)
    for (int q = 0; q < prm.relax_passes; ++q)  // the new corners relaxed again
      if (!relax_pass(g, st)) break;
  }
  st.vertices = static_cast<int>(v_.size());
  st.need_min_cells = std::numeric_limits<double>::infinity();
  for (size_t k = 0; k + 1 < v_.size(); ++k)
    if (!v_[k].frozen) st.need_min_cells = std::min(st.need_min_cells, v_[k].need);
}

// Step 4: resampling of v_ into *out, at most n points in all; the exact first and last points.
void PathShortener::resample(const P2& first, const P2& last, size_t n, double res,
                             const ShortenParams& prm, std::vector<P2>* out) const {
  const size_t m = v_.size();
  double total = 0;
  for (size_t k = 0; k + 1 < m; ++k) total += len_cells(v_[k].p, v_[k + 1].p);
  double spacing = 0;
  if (prm.resample_cells > 0 && n > m && total > 0)
    spacing = std::max(prm.resample_cells, total / static_cast<double>(n - m));
  out->push_back(first);
  for (size_t k = 0; k + 1 < m; ++k) {
    const P2& a = v_[k].p;
    const P2& b = v_[k + 1].p;
    const int parts =
        spacing > 0 ? std::max(1, static_cast<int>(std::ceil(len_cells(a, b) / spacing - 1e-9)))
                    : 1;
    for (int q = k ? 0 : 1; q < parts; ++q) {
      const double s = static_cast<double>(q) / parts;
      out->push_back({(a[0] + s * (b[0] - a[0])) * res, (a[1] + s * (b[1] - a[1])) * res});
    }
  }
  out->push_back(last);
}

ShortenStatus PathShortener::shorten(const PlanningGrid& g, const P2* pts, size_t n,
                                     double min_clear, const ShortenParams& prm,
                                     std::vector<P2>* out, ShortenStats* stats) {
  ShortenStats st;
  out->clear();
  st.status = check_input(g, pts, n, min_clear, prm);
  if (st.status == ShortenStatus::kTooFewPoints) {
    out->assign(pts, pts + n);
    st.vertices = st.pulled_vertices = static_cast<int>(n);
    if (n == 1)
      st.clearance_in_cells = st.clearance_out_cells = polyline_min_clearance_cells(g, *out);
  }
  if (st.status == ShortenStatus::kOk) {
    // The rule's clearance, raised to the metric clearance the rover needs (min_clearance_m).
    min_clear = std::max(min_clear, prm.min_clearance_m / g.resolution_m);
    const double c_in = measure_input(g, pts, n, min_clear, prm.hold_terrain, st);
    pull(g, pts, n, min_clear, c_in, prm.keep_streamline_min_clearance, st);
    refine(g, n, prm, st);
    if (!std::isfinite(st.need_min_cells)) st.need_min_cells = c_in;
    resample(pts[0], pts[n - 1], n, g.resolution_m, prm, out);
    st.length_out_m = polyline_length_m(*out);
    st.clearance_out_cells = polyline_min_clearance_cells(g, *out);
  }
  if (stats) *stats = st;
  return st.status;
}

std::vector<P2> shorten_path(const PlanningGrid& g, const std::vector<P2>& pts, double min_clear,
                             ShortenStats* stats, const ShortenParams& params) {
  PathShortener s(pts.size());
  std::vector<P2> out;
  out.reserve(pts.size());
  const ShortenStatus st = s.shorten(g, pts.data(), pts.size(), min_clear, params, &out, stats);
  if (st != ShortenStatus::kOk && st != ShortenStatus::kTooFewPoints) return pts;
  return out;
}

}  // namespace polibot::planner
