// Synthetic Mars-like terrain. Written by hand because no packaged library makes planetary DTMs
// with craters/rocks and a matching material layer; only value noise + analytic shapes are needed.
#include "polibot/maps/mars_terrain.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>

#include "polibot/maps/terrain_analysis.hpp"

namespace polibot::maps {
namespace {

// Uniform double in [a, b) from raw 64-bit draws: the standard distributions are
// implementation-defined, this keeps maps identical across standard libraries.
double uni(std::mt19937_64& rng, double a, double b) {
  return a + (b - a) * (static_cast<double>(rng() >> 11) * (1.0 / 9007199254740992.0));
}

// Value noise on a lattice of spacing `cell_m`, smoothstep-interpolated.
class ValueNoise {
 public:
  ValueNoise(std::mt19937_64& rng, double extent_m, double cell_m) : cell_m_(cell_m) {
    n_ = static_cast<int>(std::ceil(extent_m / cell_m)) + 2;
    v_.resize(static_cast<size_t>(n_) * n_);
    for (auto& x : v_) x = uni(rng, -1.0, 1.0);
  }
  double at(double x, double y) const {
    const double gx = x / cell_m_, gy = y / cell_m_;
    const int ix = std::min(static_cast<int>(gx), n_ - 2),
              iy = std::min(static_cast<int>(gy), n_ - 2);
    const double fx = gx - ix, fy = gy - iy;
    const double sx = fx * fx * (3 - 2 * fx), sy = fy * fy * (3 - 2 * fy);
    auto v = [&](int i, int j) { return v_[static_cast<size_t>(j) * n_ + i]; };
    const double a = v(ix, iy) + sx * (v(ix + 1, iy) - v(ix, iy));
    const double b = v(ix, iy + 1) + sx * (v(ix + 1, iy + 1) - v(ix, iy + 1));
    return a + sy * (b - a);
  }

 private:
  double cell_m_;
  int n_;
  std::vector<double> v_;
};

struct Crater {
  double x, y, radius, depth;
};

void add_crater(Dtm& d, const Crater& k, std::vector<uint8_t>* floor_mask) {
  const double rim = 0.25 * k.depth;    // raised rim height
  const double reach = k.radius * 2.0;  // ejecta blanket extent
  const int c0 = std::max(0, d.col_of(k.x - reach)),
            c1 = std::min(d.cols - 1, d.col_of(k.x + reach));
  const int r0 = std::max(0, d.row_of(k.y - reach)),
            r1 = std::min(d.rows - 1, d.row_of(k.y + reach));
  for (int r = r0; r <= r1; ++r)
    for (int c = c0; c <= c1; ++c) {
      const double dist = std::hypot(d.x_of(c) - k.x, d.y_of(r) - k.y);
      double h;
      if (dist < k.radius) {
        const double q = dist / k.radius;
        h = k.depth * (q * q - 1.0) + rim;  // bowl
        if (q < 0.6) (*floor_mask)[d.index(r, c)] = 1;
      } else {
        const double q = (dist - k.radius) / (0.35 * k.radius);
        h = rim * std::exp(-q * q);
      }
      d.height_m[d.index(r, c)] += static_cast<float>(h);
    }
}

bool segment_blocked(const std::vector<uint8_t>& obs, const Dtm& d, const double a[2],
                     const double b[2]) {
  const double len = std::hypot(b[0] - a[0], b[1] - a[1]);
  const int n = static_cast<int>(len / (0.5 * d.resolution_m)) + 1;
  for (int i = 0; i <= n; ++i) {
    const double t = static_cast<double>(i) / n;
    const int c = d.col_of(a[0] + t * (b[0] - a[0])), r = d.row_of(a[1] + t * (b[1] - a[1]));
    if (d.in_bounds(r, c) && obs[d.index(r, c)]) return true;
  }
  return false;
}

// Written so that NaN fails every test (NaN compares false).
void check_params(const MarsTerrainParams& p) {
  if (!(p.size_m > 0) || !(p.resolution_m > 0) || !std::isfinite(p.size_m) ||
      !std::isfinite(p.resolution_m) || !(p.size_m / p.resolution_m >= 16))
    throw std::runtime_error("generate_mars_terrain: size_m/resolution_m must give >= 16 cells");
  const double side = p.size_m / p.resolution_m;
  if (side * side > static_cast<double>(kMaxDtmCells))
    throw std::runtime_error("generate_mars_terrain: " + std::to_string(side) +
                             "^2 cells is more than the DTM limit of " +
                             std::to_string(kMaxDtmCells) + " cells");
  if (p.min_start_goal_m > p.max_start_goal_m || p.max_start_goal_m <= 0)
    throw std::runtime_error("generate_mars_terrain: bad start-goal distance range");
}

// Rolling terrain: 4 octaves of value noise + a regional tilt.
void rolling_terrain(std::mt19937_64& rng, const MarsTerrainParams& p, Dtm& d) {
  const int n = d.rows;
  std::vector<ValueNoise> octaves;
  for (int o = 0; o < 4; ++o) octaves.emplace_back(rng, p.size_m, 60.0 / (1 << o));
  const double tilt_dir = uni(rng, 0, 2 * M_PI);
  const double tilt = std::tan(p.tilt_deg * M_PI / 180.0);
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) {
      const double x = d.x_of(c), y = d.y_of(r);
      double h = 0, amp = 1.0;
      for (const auto& oc : octaves) {
        h += amp * oc.at(x, y);
        amp *= 0.45;
      }
      h = p.relief_m * h + tilt * (x * std::cos(tilt_dir) + y * std::sin(tilt_dir));
      d.height_m[d.index(r, c)] = static_cast<float>(h);
    }
}

// Start and goal 150-250 m apart, inside the margin. False if 200 draws found no such pair.
bool place_start_goal(std::mt19937_64& rng, const MarsTerrainParams& p, double margin,
                      MarsTerrain& out) {
  bool placed = false;
  for (int k = 0; k < 200 && !placed; ++k) {
    out.start_m[0] = uni(rng, margin, p.size_m - margin);
    out.start_m[1] = uni(rng, margin, p.size_m - margin);
    const double dist = uni(rng, p.min_start_goal_m, p.max_start_goal_m);
    const double ang = uni(rng, 0, 2 * M_PI);
    out.goal_m[0] = out.start_m[0] + dist * std::cos(ang);
    out.goal_m[1] = out.start_m[1] + dist * std::sin(ang);
    placed = out.goal_m[0] > margin && out.goal_m[0] < p.size_m - margin &&
             out.goal_m[1] > margin && out.goal_m[1] < p.size_m - margin;
  }
  return placed;
}

bool far_from_endpoints(const MarsTerrain& out, double x, double y, double r) {
  return std::hypot(x - out.start_m[0], y - out.start_m[1]) > r &&
         std::hypot(x - out.goal_m[0], y - out.goal_m[1]) > r;
}

// Craters: one across the start-goal segment (forces a detour), the rest scattered.
void add_craters(std::mt19937_64& rng, const MarsTerrainParams& p, MarsTerrain& out,
                 std::vector<uint8_t>* crater_floor) {
  std::vector<Crater> craters;
  {
    const double t = uni(rng, 0.4, 0.6), off = uni(rng, -4.0, 4.0);
    const double ux = std::cos(out.start_yaw_rad), uy = std::sin(out.start_yaw_rad);
    craters.push_back({out.start_m[0] + t * (out.goal_m[0] - out.start_m[0]) - uy * off,
                       out.start_m[1] + t * (out.goal_m[1] - out.start_m[1]) + ux * off,
                       p.blocking_crater_radius_m, 0.3 * p.blocking_crater_radius_m});
  }
  for (int k = 0; k < p.n_craters; ++k) {
    // Power-law-ish radius: many small, few large.
    const double u = uni(rng, 0, 1);
    const double rad =
        p.crater_radius_min_m + (p.crater_radius_max_m - p.crater_radius_min_m) * u * u;
    const double x = uni(rng, 0, p.size_m), y = uni(rng, 0, p.size_m);
    const double depth = rad * 2.0 * uni(rng, 0.1, 0.18);
    if (!far_from_endpoints(out, x, y, 2.0 * rad + 3.0)) continue;
    craters.push_back({x, y, rad, depth});
  }
  for (const auto& k : craters) add_crater(out.dtm, k, crater_floor);
}

// One rounded boulder of radius rr at (rx, ry) and its gravel apron in *rock_mask.
void add_boulder(Dtm& d, double rx, double ry, double rr, std::vector<uint8_t>* rock_mask) {
  const int n = d.rows;
  const double hr = 0.6 * rr;
  const int c0 = std::max(0, d.col_of(rx - rr)), c1 = std::min(n - 1, d.col_of(rx + rr));
  const int r0 = std::max(0, d.row_of(ry - rr)), r1 = std::min(n - 1, d.row_of(ry + rr));
  for (int r = r0; r <= r1; ++r)
    for (int c = c0; c <= c1; ++c) {
      const double q = std::hypot(d.x_of(c) - rx, d.y_of(r) - ry) / rr;
      if (q >= 1.0) continue;
      d.height_m[d.index(r, c)] += static_cast<float>(hr * std::sqrt(1.0 - q * q));
    }
  // gravel apron around the field
  const double apron = rr * 3;
  const int a0 = std::max(0, d.col_of(rx - apron)), a1 = std::min(n - 1, d.col_of(rx + apron));
  const int b0 = std::max(0, d.row_of(ry - apron)), b1 = std::min(n - 1, d.row_of(ry + apron));
  for (int r = b0; r <= b1; ++r)
    for (int c = a0; c <= a1; ++c) (*rock_mask)[d.index(r, c)] = 1;
}

// Rock fields: clusters of rounded boulders.
void add_rock_fields(std::mt19937_64& rng, const MarsTerrainParams& p, MarsTerrain& out,
                     std::vector<uint8_t>* rock_mask) {
  for (int f = 0; f < p.n_rock_fields; ++f) {
    const double fx = uni(rng, 0, p.size_m), fy = uni(rng, 0, p.size_m);
    const double spread = uni(rng, 5.0, 12.0);
    for (int k = 0; k < p.rocks_per_field; ++k) {
      const double rx = fx + spread * (uni(rng, -1, 1) + uni(rng, -1, 1)) * 0.5;
      const double ry = fy + spread * (uni(rng, -1, 1) + uni(rng, -1, 1)) * 0.5;
      const double rr = uni(rng, p.rock_radius_min_m, p.rock_radius_max_m);
      if (!far_from_endpoints(out, rx, ry, rr + 3.0)) continue;
      add_boulder(out.dtm, rx, ry, rr, rock_mask);
    }
  }
}

// Materials: regolith in low-noise patches and crater floors, gravel around rocks and in
// mid-noise patches, bedrock elsewhere. Thresholds from quantiles give the requested shares.
void assign_materials(const MarsTerrainParams& p, const ValueNoise& mat_noise,
                      const ValueNoise& mat_noise2, const std::vector<uint8_t>& crater_floor,
                      const std::vector<uint8_t>& rock_mask, Dtm& d) {
  const int n = d.rows;
  std::vector<double> m(d.height_m.size());
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c)
      m[d.index(r, c)] =
          mat_noise.at(d.x_of(c), d.y_of(r)) + 0.3 * mat_noise2.at(d.x_of(c), d.y_of(r));
  std::vector<double> sorted = m;
  auto quant = [&](double q) {
    const size_t k = std::min(sorted.size() - 1, static_cast<size_t>(q * sorted.size()));
    std::nth_element(sorted.begin(), sorted.begin() + k, sorted.end());
    return sorted[k];
  };
  const double t_sand = quant(p.sand_fraction);
  const double t_gravel = quant(std::min(1.0, p.sand_fraction + p.gravel_fraction));
  for (size_t i = 0; i < m.size(); ++i) {
    int8_t mat =
        m[i] < t_sand ? kMaterialSand : (m[i] < t_gravel ? kMaterialGravel : kMaterialPaved);
    if (rock_mask[i]) mat = kMaterialGravel;
    if (crater_floor[i]) mat = kMaterialSand;
    d.material[i] = mat;
  }
}

// Feasibility under the slope rule (Eq. 3.47) at full resolution.
bool feasible(const MarsTerrainParams& p, const MarsTerrain& out) {
  const Dtm& d = out.dtm;
  const int n = d.rows;
  const SlopeMap slope = compute_slope(d);
  const auto obs = obstacle_map(d, slope, p.max_safe_slope_deg * M_PI / 180.0);
  const auto clear = clearance_cells(obs, n, n);
  const int sr = d.row_of(out.start_m[1]), sc = d.col_of(out.start_m[0]);
  const int gr = d.row_of(out.goal_m[1]), gc = d.col_of(out.goal_m[0]);
  const double need = 1.0 / p.resolution_m;  // >= 1 m clearance at start and goal
  if (clear[d.index(sr, sc)] < need || clear[d.index(gr, gc)] < need) return false;
  std::vector<int32_t> labels;
  label_components(obs, n, n, &labels);
  if (labels[d.index(sr, sc)] != labels[d.index(gr, gc)]) return false;
  return segment_blocked(obs, d, out.start_m, out.goal_m);
}

}  // namespace

MarsTerrain generate_mars_scenario(const MarsTerrainParams& p) {
  check_params(p);
  const int n = static_cast<int>(std::lround(p.size_m / p.resolution_m));
  std::mt19937_64 rng(p.seed);
  const double margin = std::min(15.0, 0.1 * p.size_m);
  // Every attempt draws from the one generator in this order: terrain, material noise, start and
  // goal, craters, rocks.
  for (int attempt = 1; attempt <= p.max_attempts; ++attempt) {
    MarsTerrain out;
    out.attempts = attempt;
    Dtm& d = out.dtm;
    d.resize(n, n, p.resolution_m);
    rolling_terrain(rng, p, d);
    ValueNoise mat_noise(rng, p.size_m, 25.0), mat_noise2(rng, p.size_m, 8.0);
    if (!place_start_goal(rng, p, margin, out)) continue;
    out.start_yaw_rad = std::atan2(out.goal_m[1] - out.start_m[1], out.goal_m[0] - out.start_m[0]);
    std::vector<uint8_t> crater_floor(d.height_m.size(), 0), rock_mask(d.height_m.size(), 0);
    add_craters(rng, p, out, &crater_floor);
    add_rock_fields(rng, p, out, &rock_mask);
    assign_materials(p, mat_noise, mat_noise2, crater_floor, rock_mask, d);
    if (feasible(p, out)) return out;
  }
  throw std::runtime_error("generate_mars_terrain: no feasible layout in " +
                           std::to_string(p.max_attempts) + " attempts (seed " +
                           std::to_string(p.seed) + ")");
}

Dtm generate_mars_terrain(const MarsTerrainParams& params) {
  return generate_mars_scenario(params).dtm;
}

}  // namespace polibot::maps
