#include "polibot/sim/terrain.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <stdexcept>

#include "polibot/maps/dtm.hpp"
#include "polibot/maps/mars_terrain.hpp"

namespace polibot::sim {
namespace {

uint64_t mix(uint64_t z) {  // splitmix64 finaliser: a cheap, well-distributed integer hash
  z += 0x9E3779B97F4A7C15ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}
// Value in [-1, 1) at integer lattice point (i, j) for a seed.
double lattice(int64_t i, int64_t j, uint64_t seed) {
  const uint64_t h =
      mix(seed ^ mix(static_cast<uint64_t>(i) * 0x632BE59BD9B4E019ull ^ static_cast<uint64_t>(j)));
  return static_cast<double>(h >> 11) * (2.0 / 9007199254740992.0) - 1.0;
}

}  // namespace

std::string terrain_file_path(core::ParamReader& terrain, const std::string& key) {
  if (!terrain.has(key)) return "";
  const std::string p = terrain.get_string(key);
  if (p.empty() || p.rfind("${POLIBOT_MAP_DIR}", 0) == 0) return p;
  return std::filesystem::absolute(terrain.get_path(key)).lexically_normal().string();
}

Terrain Terrain::from_params(core::ParamReader& r, const MaterialProps materials[kMaterialCount],
                             uint64_t seed, double bridge_m, double envelope_slope,
                             int wrap_levels) {
  Terrain t;
  for (int i = 0; i < kMaterialCount; ++i) t.materials_[i] = materials[i];
  t.seed_ = seed;
  t.noise_.resize(512 * 512);
  for (size_t i = 0; i < t.noise_.size(); ++i)
    t.noise_[i] = static_cast<float>(
        lattice(static_cast<int64_t>(i >> 9), static_cast<int64_t>(i & 511), seed));
  t.type_ = r.get_enum("type", {"flat", "bump", "ditch", "step", "iso8608", "strips", "dtm"});
  t.default_material_ = static_cast<int8_t>(
      r.get_int("material", 0, kMaterialCount - 1, 0));  // 0 paved, 1 gravel, 2 sand
  t.patch_resolution_m_ = r.get_double("patch_resolution_m", 0.01, 10.0, 0.25);
  t.read_patches(r);

  if (t.type_ == "dtm") {
    maps::DtmLoadOptions opt;
    opt.pixel_size_m = r.get_double("pixel_size_m", 0.0, 1000.0, 1.0);
    opt.png_scale_m = r.get_double("png_scale_m", 1e-9, 1000.0, 0.001);
    auto expand = [](std::string path) {
      // "${POLIBOT_MAP_DIR}/..." -> $POLIBOT_MAP_DIR (default: polibot_maps in the system's
      // temporary folder, $TMPDIR or /tmp, as std::filesystem::temp_directory_path() gives it)
      const std::string key = "${POLIBOT_MAP_DIR}";
      if (path.rfind(key, 0) == 0) {
        const char* env = std::getenv("POLIBOT_MAP_DIR");
        const std::string dir =
            env && *env ? std::string(env)
                        : (std::filesystem::temp_directory_path() / "polibot_maps").string();
        path = dir + path.substr(key.size());
      }
      return path;
    };
    // A site shipped beside its scenario (scenarios/maps/climb_dtm.tif) or the map folder's.
    const std::string dtm_path = expand(terrain_file_path(r, "dtm_file"));
    const std::string mat_path =
        r.has("material_file") ? expand(terrain_file_path(r, "material_file")) : "";
    const bool generate = r.get_bool("generate_mars_if_missing", false);
    const int64_t mars_seed = r.get_int("mars_seed", 0, INT64_MAX, 1);
    if (generate) {
      // The seeded synthetic Mars map of polibot_maps (same seed -> same map): written once so the
      // planner and the simulator load the same files; its start pose is offered to the scenario.
      maps::MarsTerrainParams mp;
      mp.seed = static_cast<uint64_t>(mars_seed);
      const maps::MarsTerrain mars = maps::generate_mars_scenario(mp);
      t.has_start_ = true;
      t.start_[0] = mars.start_m[0];
      t.start_[1] = mars.start_m[1];
      t.start_[2] = mars.start_yaw_rad;
      std::error_code ec;
      if (!std::filesystem::exists(dtm_path) ||
          (!mat_path.empty() && !std::filesystem::exists(mat_path))) {
        std::filesystem::create_directories(std::filesystem::path(dtm_path).parent_path(), ec);
        if (!mat_path.empty())
          std::filesystem::create_directories(std::filesystem::path(mat_path).parent_path(), ec);
        maps::save_dtm_geotiff(mars.dtm, dtm_path);
        if (!mat_path.empty()) maps::save_material_map(mars.dtm, mat_path);
      }
    }
    maps::Dtm dtm = maps::load_dtm(dtm_path, opt);
    if (!mat_path.empty()) maps::load_material_map(dtm, mat_path);
    t.is_dtm_ = true;
    t.rows_ = dtm.rows;
    t.cols_ = dtm.cols;
    t.res_ = dtm.resolution_m;
    t.grid_.resize(dtm.height_m.size());
    // Unknown cells (nodata) become the lowest known height: the rover never drives there
    // because the planner treats them as unknown, and the physics stays finite.
    float lowest = 0.0f;
    bool any = false;
    for (size_t i = 0; i < dtm.height_m.size(); ++i)
      if (dtm.known[i] && std::isfinite(dtm.height_m[i])) {
        lowest = any ? std::min(lowest, dtm.height_m[i]) : dtm.height_m[i];
        any = true;
      }
    for (size_t i = 0; i < dtm.height_m.size(); ++i)
      t.grid_[i] = (dtm.known[i] && std::isfinite(dtm.height_m[i])) ? dtm.height_m[i] : lowest;
    t.grid_material_.resize(t.grid_.size(), t.default_material_);
    if (dtm.material.size() == t.grid_.size())
      for (size_t i = 0; i < t.grid_.size(); ++i)
        t.grid_material_[i] = dtm.material[i] >= 0 ? dtm.material[i] : t.default_material_;
    t.x_min_ = 0.0;
    t.y_min_ = 0.0;
    t.x_max_ = dtm.width_m();
    t.y_max_ = dtm.height_extent_m();
    t.patch_resolution_m_ = t.res_;
    return t;
  }

  // Procedural profiles along x, constant across y.
  t.build_profile(r);
  if (wrap_levels > 0) {
    t.close_profile(bridge_m, 0.0);  // bridged only: the slope is the load's (wrap table)
    t.build_wrap_table(bridge_m, wrap_levels);
  } else {
    t.close_profile(bridge_m, envelope_slope);
  }
  return t;
}

// Material patches (rectangles overriding the material).
void Terrain::read_patches(core::ParamReader& r) {
  if (r.has("patches")) {
    core::ParamReader p = r.child("patches");
    const auto x0 = p.get_double_list("x_min_m", -1e6, 1e6);
    const auto x1 = p.get_double_list("x_max_m", -1e6, 1e6, static_cast<int>(x0.size()));
    const auto y0 = p.get_double_list("y_min_m", -1e6, 1e6, static_cast<int>(x0.size()));
    const auto y1 = p.get_double_list("y_max_m", -1e6, 1e6, static_cast<int>(x0.size()));
    const auto m =
        p.get_double_list("material", 0, kMaterialCount - 1, static_cast<int>(x0.size()));
    p.finish();
    for (size_t i = 0; i < x0.size(); ++i)
      patches_.push_back({x0[i], x1[i], y0[i], y1[i], static_cast<int8_t>(m[i])});
  }
}

// Profile along x of the procedural types (bump Eq. 4.12, ditch, step, strips, ISO 8608).
void Terrain::build_profile(core::ParamReader& r) {
  const double length = r.get_double("length_m", 1.0, 10000.0, 30.0);
  const double width = r.get_double("width_m", 1.0, 10000.0, 6.0);
  x_min_ = 0.0;
  x_max_ = length;
  y_min_ = -0.5 * width;
  y_max_ = 0.5 * width;
  profile_dx_ = r.get_double("profile_resolution_m", 0.0005, 0.1, 0.002);
  feature_x_m_ = r.get_double("feature_x_m", 0.0, length, 0.0);
  const int n = static_cast<int>(std::ceil(length / profile_dx_)) + 2;
  profile_.assign(n, 0.0);
  auto x_of = [&](int i) { return profile_x0_ + i * profile_dx_; };
  if (type_ == "bump") {
    // Eq. 4.12: z = H/2 (1 + cos(2 pi (x - x0) / W)) for |x - x0| <= W/2.
    const double hh = r.get_double("height_m", 0.0, 1.0, 0.035);
    const double w = r.get_double("bump_width_m", 0.001, 10.0, 0.070);
    feature_len_m_ = w;
    for (int i = 0; i < n; ++i) {
      const double u = x_of(i) - feature_x_m_;
      if (std::abs(u) <= 0.5 * w) profile_[i] = 0.5 * hh * (1.0 + std::cos(2.0 * M_PI * u / w));
    }
  } else if (type_ == "ditch") {
    const double depth = r.get_double("depth_m", 0.0, 2.0, 0.065);
    const double len = r.get_double("ditch_length_m", 0.01, 10.0, 0.40);
    feature_len_m_ = len;
    for (int i = 0; i < n; ++i) {
      const double u = x_of(i) - feature_x_m_;
      if (u >= 0.0 && u <= len) profile_[i] = -depth;
    }
  } else if (type_ == "step") {
    const double hh = r.get_double("height_m", 0.0, 2.0, 0.130);
    for (int i = 0; i < n; ++i)
      if (x_of(i) >= feature_x_m_) profile_[i] = -hh;
  } else if (type_ == "strips") {
    strips_profile(r, n);
  } else if (type_ == "iso8608") {
    iso8608_profile(r, n, length);
  }
}

// Track of rigid strips (section 4.2.4.2).
void Terrain::strips_profile(core::ParamReader& r, int n) {
  auto x_of = [&](int i) { return profile_x0_ + i * profile_dx_; };

  // Track of rigid strips (section 4.2.4.2): strip_width wide, gap apart, heights between
  // h_min and h_max. Fig. 4.23's exact sequence is not in the text: heights rise by equal
  // steps from h_min to h_max and fall back (DESIGN), so consecutive strips differ a little.
  const double hmin = r.get_double("h_min_m", 0.0, 1.0, 0.065);
  const double hmax = r.get_double("h_max_m", 0.0, 1.0, 0.125);
  const double sw = r.get_double("strip_width_m", 0.005, 1.0, 0.060);
  const double gap = r.get_double("gap_m", 0.005, 1.0, 0.100);
  const int count = static_cast<int>(r.get_int("strip_count", 1, 10000, 40));
  feature_len_m_ = count * (sw + gap);
  const int half = std::max(1, count / 2);
  for (int k = 0; k < count; ++k) {
    const int up = k < half ? k : count - 1 - k;
    const double hk =
        hmin + (hmax - hmin) * std::min(1.0, static_cast<double>(up) / std::max(1, half - 1));
    const double xs = feature_x_m_ + k * (sw + gap);
    for (int i = 0; i < n; ++i)
      if (x_of(i) >= xs && x_of(i) < xs + sw) profile_[i] = hk;
  }
}

// ISO 8608 random profile.
void Terrain::iso8608_profile(core::ParamReader& r, int n, double length) {
  auto x_of = [&](int i) { return profile_x0_ + i * profile_dx_; };

  // ISO 8608 displacement PSD Gd(n) = Gd(n0) (n/n0)^-2, n0 = 0.1 cycles/m; classes A..H have
  // Gd(n0) = 16e-6 * 4^k m^3 (geometric means). Realised as a sum of cosines with seeded random
  // phases over [n_min, n_max] (standard ISO 8608 Annex method).
  const std::string cls = r.get_enum("iso_class", {"A", "B", "C", "D", "E", "F", "G", "H"}, "F");
  const double n_min = r.get_double("n_min_cycles_m", 1e-4, 10.0, 0.11);
  const double n_max = r.get_double("n_max_cycles_m", 0.01, 1000.0, 10.0);
  const int harmonics = static_cast<int>(r.get_int("harmonics", 10, 100000, 2000));
  const double len = r.get_double("profile_length_m", 0.1, 10000.0, length - feature_x_m_);
  feature_len_m_ = len;
  const double gd0 = 16e-6 * std::pow(4.0, cls[0] - 'A');
  const double n0 = 0.1;
  std::mt19937_64 rng(seed_ ^ 0x150860ull);
  std::uniform_real_distribution<double> phase(0.0, 2.0 * M_PI);
  const double dn = (n_max - n_min) / harmonics;
  std::vector<double> amp(harmonics), nn(harmonics), ph(harmonics);
  for (int k = 0; k < harmonics; ++k) {
    nn[k] = n_min + (k + 0.5) * dn;
    amp[k] = std::sqrt(2.0 * gd0 * (n0 / nn[k]) * (n0 / nn[k]) * dn);
    ph[k] = phase(rng);
  }
  // Fade in over 1 m so the profile starts at zero height.
  for (int i = 0; i < n; ++i) {
    const double u = x_of(i) - feature_x_m_;
    if (u < 0.0 || u > len) continue;
    double z = 0.0;
    for (int k = 0; k < harmonics; ++k) z += amp[k] * std::cos(2.0 * M_PI * nn[k] * u + ph[k]);
    const double fade = std::min({1.0, u / 1.0, (len - u) / 1.0});
    profile_[i] = z * fade;
  }
}

// Belt bridging and enveloping of the procedural profile (what the belt under a road wheel rests
// on).
void Terrain::close_profile(double bridge_m, double envelope_slope) {
  const int n = static_cast<int>(profile_.size());
  // Belt bridging: the tensioned belt under a road wheel spans a pit (a concavity lower than both
  // of its supports) narrower than bridge_m as a straight chord between the two supports (taut
  // string; the belt's sag under the wheel load is neglected), so the wheel sees
  //   h_b(x) = max(h(x), max over admissible chords a < x < b, b - a <= bridge_m of the line
  //   h(a)..h(b)),
  // a chord being admissible when the profile inside it stays below both ends (it spans a pit; a
  // chord up the concave foot of a bump is not: there the wheels hold the belt on the ground).
  // Across a gap between supports of different heights (the strips: 100 mm apart, 65..125 mm
  // high) the wheel thus rides a ramp from one corner to the other over the whole gap. The former
  // flat-element closing filled the gap only to the lower support, which turned every height
  // difference between strips into a steep step (0.6 slope after the enveloping below) that shook
  // the hull at each strip (VA rms 4-5x the thesis on the strips, unlocked = locked).
  const int w = std::max(0, static_cast<int>(std::lround(0.5 * bridge_m / profile_dx_)));
  profile_closed_ = profile_;
  if (w > 0) {
    const int wc = 2 * w;
    for (int i = 0; i < n; ++i) {
      const double hi = profile_[i];
      double inner_max = -1e30;  // max of the profile strictly inside (i, j)
      for (int j = i + 2; j <= std::min(n - 1, i + wc); ++j) {
        inner_max = std::max(inner_max, profile_[j - 1]);
        const double hj = profile_[j];
        if (inner_max >= std::min(hi, hj)) {
          if (inner_max >= hi) break;  // no longer chord from i spans a pit either
          continue;
        }
        const double slope = (hj - hi) / (j - i);
        for (int k = i + 1; k < j; ++k) {
          const double hc = hi + slope * (k - i);
          if (hc > profile_closed_[k]) profile_closed_[k] = hc;
        }
      }
    }
  }
  // Belt enveloping of sharp convex features: the tensioned belt under a road wheel cannot bend
  // around a corner, it leaves it as a straight ramp, so the wheel sees a slope-limited
  // dilation h(x) = max_u (h(x + u) - s |u|), |u| <= bridge_m (s = envelope_slope).
  if (w > 0 && envelope_slope > 0.0) {
    const int wd = 2 * w;
    const double ds = envelope_slope * profile_dx_;
    std::vector<double> env(n);
    for (int i = 0; i < n; ++i) {
      double m = profile_closed_[i];
      for (int j = std::max(0, i - wd); j <= std::min(n - 1, i + wd); ++j)
        m = std::max(m, profile_closed_[j] - ds * std::abs(j - i));
      env[i] = m;
    }
    profile_closed_.swap(env);
  }
}

// Load-dependent belt wrap (belt_wrap_from_load): the slope-limited dilation of close_profile()
// for wrap_levels + 1 slopes at once, built once (a per-step rebuild of the profile would cost
// O(n) per wheel; a per-sample scan of the window 121 terrain samples per wheel sample).
void Terrain::build_wrap_table(double bridge_m, int levels) {
  const int n = static_cast<int>(profile_closed_.size());
  const int wd = 2 * std::max(0, static_cast<int>(std::lround(0.5 * bridge_m / profile_dx_)));
  wrap_levels_ = levels;
  wrap_table_.assign(static_cast<size_t>(levels + 1) * n, 0.0);
  for (int k = 0; k <= levels; ++k) {
    double* row = &wrap_table_[static_cast<size_t>(k) * n];
    if (k == levels || wd == 0) {  // q = 1: the belt wraps any corner (vertical ramp)
      std::copy(profile_closed_.begin(), profile_closed_.end(), row);
      continue;
    }
    const double q = static_cast<double>(k) / levels;
    const double ds = q / std::sqrt(1.0 - q * q) * profile_dx_;  // tan(asin q) per sample
    for (int i = 0; i < n; ++i) {
      double m = profile_closed_[i];
      for (int j = std::max(0, i - wd); j <= std::min(n - 1, i + wd); ++j)
        m = std::max(m, profile_closed_[j] - ds * std::abs(j - i));
      row[i] = m;
    }
  }
}

double Terrain::wheel_height_wrapped(double x, double y, double q) const {
  if (is_dtm_ || wrap_levels_ <= 0) return wheel_height(x, y);
  const int n = static_cast<int>(profile_closed_.size());
  const double u = std::clamp((x - profile_x0_) / profile_dx_, 0.0, n - 1.0);
  const int i = std::min(static_cast<int>(u), n - 2);
  const double f = u - i;
  const double ql = std::clamp(q, 0.0, 1.0) * wrap_levels_;
  const int k = std::min(static_cast<int>(ql), wrap_levels_ - 1);
  const double g = ql - k;
  const double* r0 = &wrap_table_[static_cast<size_t>(k) * n + i];
  const double* r1 = r0 + n;
  const double h0 = r0[0] * (1.0 - f) + r0[1] * f;
  const double h1 = r1[0] * (1.0 - f) + r1[1] * f;
  return h0 * (1.0 - g) + h1 * g + roughness(x, y, props(material(x, y)));
}

double Terrain::closed_at(double x) const {
  const double u = (x - profile_x0_) / profile_dx_;
  if (u <= 0.0) return profile_closed_.front();
  const int i = static_cast<int>(u);
  if (i >= static_cast<int>(profile_closed_.size()) - 1) return profile_closed_.back();
  const double f = u - i;
  return profile_closed_[i] * (1.0 - f) + profile_closed_[i + 1] * f;
}

double Terrain::wheel_height(double x, double y) const {
  if (is_dtm_) return height(x, y);
  return closed_at(x) + roughness(x, y, props(material(x, y)));
}

double Terrain::profile_rms_m() const {
  if (profile_.empty() || feature_len_m_ <= 0.0) return 0.0;
  const int i0 = std::max(0, static_cast<int>((feature_x_m_ + 1.0 - profile_x0_) / profile_dx_));
  const int i1 =
      std::min(static_cast<int>(profile_.size()),
               static_cast<int>((feature_x_m_ + feature_len_m_ - 1.0 - profile_x0_) / profile_dx_));
  double s = 0.0, s2 = 0.0;
  int cnt = 0;
  for (int i = i0; i < i1; ++i) {
    s += profile_[i];
    s2 += profile_[i] * profile_[i];
    ++cnt;
  }
  if (cnt == 0) return 0.0;
  const double mean = s / cnt;
  return std::sqrt(std::max(0.0, s2 / cnt - mean * mean));
}

double Terrain::profile_at(double x) const {
  const double u = (x - profile_x0_) / profile_dx_;
  if (u <= 0.0) return profile_.front();
  const int i = static_cast<int>(u);
  if (i >= static_cast<int>(profile_.size()) - 1) return profile_.back();
  const double f = u - i;
  return profile_[i] * (1.0 - f) + profile_[i + 1] * f;
}

double Terrain::base_height(double x, double y) const {
  if (!is_dtm_) return profile_at(x);
  // Bilinear between cell centres, clamped at the borders.
  double u = x / res_ - 0.5, v = y / res_ - 0.5;
  u = std::clamp(u, 0.0, static_cast<double>(cols_ - 1));
  v = std::clamp(v, 0.0, static_cast<double>(rows_ - 1));
  const int c0 = std::min(static_cast<int>(u), cols_ - 2 < 0 ? 0 : cols_ - 2);
  const int r0 = std::min(static_cast<int>(v), rows_ - 2 < 0 ? 0 : rows_ - 2);
  const int c1 = std::min(c0 + 1, cols_ - 1), r1 = std::min(r0 + 1, rows_ - 1);
  const double fu = u - c0, fv = v - r0;
  const double h00 = grid_[static_cast<size_t>(r0) * cols_ + c0];
  const double h01 = grid_[static_cast<size_t>(r0) * cols_ + c1];
  const double h10 = grid_[static_cast<size_t>(r1) * cols_ + c0];
  const double h11 = grid_[static_cast<size_t>(r1) * cols_ + c1];
  return (h00 * (1 - fu) + h01 * fu) * (1 - fv) + (h10 * (1 - fu) + h11 * fu) * fv;
}

int8_t Terrain::material(double x, double y) const {
  if (is_dtm_) {
    const int c = std::clamp(static_cast<int>(std::floor(x / res_)), 0, cols_ - 1);
    const int rr = std::clamp(static_cast<int>(std::floor(y / res_)), 0, rows_ - 1);
    int8_t m = grid_material_[static_cast<size_t>(rr) * cols_ + c];
    for (const Patch& p : patches_)
      if (x >= p.x0 && x < p.x1 && y >= p.y0 && y < p.y1) m = p.m;
    return m;
  }
  int8_t m = default_material_;
  for (const Patch& p : patches_)
    if (x >= p.x0 && x < p.x1 && y >= p.y0 && y < p.y1) m = p.m;
  return m;
}

double Terrain::roughness(double x, double y, const MaterialProps& p) const {
  if (p.roughness_rms_m <= 0.0) return 0.0;
  // Value noise on a lattice of spacing corr with smoothstep interpolation (rms of the
  // interpolated field ~ 0.52 of the lattice rms 1/sqrt(3); scaled back to roughness_rms).
  const double u = x / p.roughness_corr_m, v = y / p.roughness_corr_m;
  const double fu0 = std::floor(u), fv0 = std::floor(v);
  const int64_t i = static_cast<int64_t>(fu0), j = static_cast<int64_t>(fv0);
  double fu = u - fu0, fv = v - fv0;
  fu = fu * fu * (3.0 - 2.0 * fu);
  fv = fv * fv * (3.0 - 2.0 * fv);
  // Seeded lattice table (512 x 512, periodic: 512 correlation lengths, >= 15 m), offset per
  // correlation length so materials do not share a pattern.
  const int64_t off = static_cast<int64_t>(p.roughness_corr_m * 1e4) * 131;
  auto lat = [&](int64_t a, int64_t b) {
    return static_cast<double>(
        noise_[static_cast<size_t>(((a + off) & 511) * 512 + ((b + off) & 511))]);
  };
  const double a = lat(i, j), b = lat(i + 1, j);
  const double c = lat(i, j + 1), d = lat(i + 1, j + 1);
  const double val = (a * (1 - fu) + b * fu) * (1 - fv) + (c * (1 - fu) + d * fu) * fv;
  return val * p.roughness_rms_m * 3.3;  // 3.3 ~ 1 / (0.52 / sqrt(3))
}

double Terrain::height(double x, double y) const {
  return base_height(x, y) + roughness(x, y, props(material(x, y)));
}

}  // namespace polibot::sim
