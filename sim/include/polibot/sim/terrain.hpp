#pragma once
// Terrain for the simulator: a height function z = h(x, y) (map frame, metres, z up) and a
// material layer, built from a DTM file (via polibot_maps' load_dtm, so every GDAL format and
// 16-bit PNG) or from a procedural profile along x (flat, sinusoidal bump Eq. 4.12, ditch, step
// down, ISO 8608 random profile, track of rigid strips).
//
// Materials (paved, gravel, sand) differ like real ground does, through physics only: contact
// modulus (compliance / Bekker sinkage), friction, rolling resistance and small-scale roughness.
// Nothing downstream ever sees the material id except the simulator's ground-truth channel.
//
// Query functions are const, allocation-free and deterministic (roughness is a seeded hash-based
// value noise, not a random stream). Construction throws polibot::core::ParamError /
// std::runtime_error naming the key or file.
#include <cstdint>
#include <string>
#include <vector>

#include "polibot/core/params.hpp"

namespace polibot::sim {

// Number of steps in q = sin(wrap angle) of the load-dependent belt wrap table
// (belt_wrap_from_load; Terrain::wheel_height_wrapped): 32 keeps the interpolation error of the
// ramp height below 1 mm for q <= 0.9 within the 0.24 m window.
constexpr int kBeltWrapLevels = 32;

enum MaterialId : int8_t { kPaved = 0, kGravel = 1, kSand = 2, kMaterialCount = 3 };

// Ground-contact properties of one material (per unit track width where noted).
struct MaterialProps {
  // Contact pressure law p = k * z (Bekker with n = 1: k = k_c/b + k_phi), so the force per metre
  // of track-terrain contact line is  b * k * z  = modulus_n_m2 * z.
  double modulus_n_m2 = 3e6;     // b*k, N/m per m of depth (hard ground: rubber track compliance)
  double damping_n_s_m = 800.0;  // contact damping per wheel, N s/m (reached at 1 mm depth)
  double mu_static = 0.9;        // friction peak (reached at slip speed v_stiction)
  double mu_dynamic = 0.7;       // sliding friction (reached at v_friction)
  double v_stiction_m_s = 0.1;
  double v_friction_m_s = 0.5;
  double rolling_resistance = 0.03;  // motion resistance / normal load (track losses + compaction)
  double roughness_rms_m = 0.0005;   // small-scale height roughness
  double roughness_corr_m = 0.02;    // its correlation length
};

// A dtm terrain's file key (`dtm_file`, `material_file`) as the scenario names it: a path that
// starts with "${POLIBOT_MAP_DIR}" verbatim (the caller knows its map folder), any other made
// absolute against the folder of the file that gave the value (the scenario). "" when absent.
std::string terrain_file_path(core::ParamReader& terrain, const std::string& key);

class Terrain {
 public:
  // `r` is the scenario's `terrain` mapping; `materials` the simulator's material table; `seed`
  // the scenario seed. Reads (and checks) every key; the caller finish()es r.
  // bridge_m: the belt bridges terrain concavities narrower than this; envelope_slope: it leaves
  // sharp convex corners as ramps of at most this slope within 2 bridge_m (see wheel_height()).
  // wrap_levels > 0 (belt_wrap_from_load): the envelope slope is chosen per query instead (see
  // wheel_height_wrapped()); envelope_slope is then ignored and wheel_height() is the bridged
  // profile (+ roughness) only.
  static Terrain from_params(core::ParamReader& r, const MaterialProps materials[kMaterialCount],
                             uint64_t seed, double bridge_m = 0.0, double envelope_slope = 0.0,
                             int wrap_levels = 0);

  double height(double x, double y) const;       // with material roughness, m
  double base_height(double x, double y) const;  // without roughness, m
  // Height the belt wrapped on a road wheel rests on: pits narrower than bridge_m (strips, gaps)
  // bridged by straight chords between their two supports, since a tensioned steel-cord belt
  // spans them taut, then slope-limited around sharp corners (the belt runs off an edge or onto a
  // bump as a ramp), plus the material roughness. Equals height() for DTM terrain.
  double wheel_height(double x, double y) const;
  // The same with the envelope slope set by the load on the wheel (belt_wrap_from_load): the belt
  // leaves a corner at the angle a whose sine is q = N / (sides T) (a string of tension T bent by
  // a point load N), so the bridged profile is enveloped with slope tan(asin(q)) within 2
  // bridge_m: q = 0 (unloaded wheel) holds the belt level with the highest corner in reach, q = 1
  // follows the bridged profile. Tabulated at wrap_levels + 1 values of q when the terrain is
  // built and interpolated linearly in q (const, allocation-free). Equals height() for DTM terrain.
  double wheel_height_wrapped(double x, double y, double q) const;
  int8_t material(double x, double y) const;  // MaterialId
  const MaterialProps& props(int8_t m) const {
    return materials_[m < 0 || m >= kMaterialCount ? 0 : m];
  }

  // Map extent (for the perceived patch and the start pose check), m.
  double x_min() const { return x_min_; }
  double x_max() const { return x_max_; }
  double y_min() const { return y_min_; }
  double y_max() const { return y_max_; }
  double patch_resolution_m() const { return patch_resolution_m_; }
  // Feature position along x (bump centre / ditch / step edge / profile start), m.
  double feature_x_m() const { return feature_x_m_; }
  double feature_length_m() const { return feature_len_m_; }
  const std::string& type() const { return type_; }
  // Start pose offered by a generated map (x, y, yaw), if any.
  bool has_start() const { return has_start_; }
  const double* start() const { return start_; }
  // RMS of the base profile over the feature region (ISO check), m.
  double profile_rms_m() const;

 private:
  void read_patches(core::ParamReader& r);
  void build_profile(core::ParamReader& r);  // procedural types: profile_ along x
  void strips_profile(core::ParamReader& r, int n);
  void iso8608_profile(core::ParamReader& r, int n, double length);
  void close_profile(double bridge_m, double envelope_slope);  // profile_closed_
  void build_wrap_table(double bridge_m, int levels);          // wrap_table_ from profile_closed_
  double profile_at(double x) const;
  double closed_at(double x) const;
  double roughness(double x, double y, const MaterialProps& p) const;
  std::string type_;
  MaterialProps materials_[kMaterialCount];
  uint64_t seed_ = 1;
  std::vector<float> noise_;  // roughness lattice values in [-1, 1)
  // 1-D profile table along x (procedural types)
  double profile_x0_ = 0.0;
  double profile_dx_ = 0.002;
  std::vector<double> profile_;
  std::vector<double> profile_closed_;
  // belt_wrap_from_load: row k (k = 0..wrap_levels_) is the bridged profile enveloped with slope
  // tan(asin(k / wrap_levels_)), rows of profile_closed_.size() each (row wrap_levels_: bridged).
  int wrap_levels_ = 0;
  std::vector<double> wrap_table_;
  // DTM grid (type dtm)
  bool is_dtm_ = false;
  int rows_ = 0, cols_ = 0;
  double res_ = 1.0;
  std::vector<float> grid_;
  std::vector<int8_t> grid_material_;
  // material patches (procedural): axis-aligned boxes, last match wins; default material
  int8_t default_material_ = kPaved;
  struct Patch {
    double x0, x1, y0, y1;
    int8_t m;
  };
  std::vector<Patch> patches_;
  double x_min_ = 0, x_max_ = 0, y_min_ = 0, y_max_ = 0;
  double patch_resolution_m_ = 0.25;
  double feature_x_m_ = 0.0;
  double feature_len_m_ = 0.0;
  bool has_start_ = false;
  double start_[3] = {};
};

}  // namespace polibot::sim
