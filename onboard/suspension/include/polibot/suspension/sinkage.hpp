#pragma once
// Static sinkage of Polibot on deformable terrain, for the planner's cost c4 (thesis 3.3.4,
// Eq. 3.61):
//  1. load on each track from the transversal slope gamma (Eqs. 3.74-3.75, rover at rest:
//     r = 0, dv_y/dt = 0):  W^{r,l} = m [ g cos(gamma) / 2 -/+ (h / B) g sin(gamma) ]
//     (h: CoG height over the ground from the model's baseline, B: track gauge)
//  2. the four road wheel loads N3..N6 of that track from the suspension model (section 3.2.2),
//     precomputed at construction as a table over the track load W and the longitudinal slope
//     delta, bilinear interpolation in between (clamped at the table edges);
//  3. sinusoidal pressure under the rigid track (Fig. 3.26): a half-cosine lobe per road wheel,
//     peak under the wheel, zero at the mid-points between neighbouring wheels (and the same
//     half-span beyond W3 and W6), peak chosen so that the lobe integrates to N_i:
//     p_max,i = pi N_i / (2 b (a_left + a_right));
//  4. Bekker (Eq. 3.76): z = (p / (k_c / b + k_phi))^(1/n), b = track width.
// The result is the sinkage of the worse track: the largest peak sinkage over both tracks
// (a rigid track rests at the depth of its most loaded point).
#include <array>

#include "polibot/core/world.hpp"
#include "polibot/suspension/geometry.hpp"

namespace polibot::suspension {

// Bekker pressure-sinkage parameters (Eq. 3.76) in the units of thesis section 4.3:
//   n      dimensionless exponent (> 0)
//   k_c    cohesive modulus,   kN / m^(n+1)
//   k_phi  frictional modulus, kN / m^(n+2)
// (The thesis prints kN/m^(n-1) and kN/m^(n-2); the standard Bekker units above are meant.)
// (rigid is not read here: a caller with a rigid soil does not ask for its sinkage.)
using BekkerParams = core::WorldSoil;

// Terrain parameters are inputs, not constants of this library: the planner passes its per-material
// table (planner.yaml + the regolith of thesis section 4.3 from thesis-reference.json) and the
// onboard process the `sinkage` block of suspension.yaml.

struct SinkageOptions {
  int load_samples = 9;            // table points over W
  double load_min_fraction = 0.1;  // W range as fractions of the robot weight m g
  double load_max_fraction = 1.0;
  int slope_samples = 13;         // table points over delta
  double slope_max_rad = 0.5236;  // |delta| range (30 deg)
  // g of Eqs. 3.74-3.75 and of the table's wheel loads, m/s^2 (Mars 3.721); <= 0 takes the
  // geometry file's value. The loads (and so the spring deflections) scale with it.
  double gravity_m_s2 = 0.0;
};

struct TrackSinkage {
  std::array<double, 2> load_n{};                  // W per track (0 left, 1 right), N
  std::array<std::array<double, 4>, 2> wheel_n{};  // N3..N6 per track, N
  std::array<double, 2> peak_pressure_pa{};
  std::array<double, 2> sinkage_m{};  // peak sinkage per track, m
};

class SinkageService {
 public:
  // Builds the wheel-load table with the suspension model (slow: ~100 solves; do it at init).
  // Throws std::runtime_error if the model cannot be solved at the nominal load on flat ground.
  explicit SinkageService(const PolibotGeometry& geometry, const SinkageOptions& options = {});

  // Static sinkage of the worse track, m. longitudinal_slope_rad = delta (Eq. 3.72, > 0 when
  // the front is higher); lateral_slope_rad = gamma (Eq. 3.73; with the signs of Eqs. 3.74-3.75
  // gamma > 0 moves load to the LEFT track).
  // No allocation, no exceptions. Returns -1.0 for invalid input (NaN slope, |slope| >= 90 deg,
  // n <= 0, k_c < 0, k_phi < 0, or k_c / b + k_phi <= 0).
  double sinkage_m(double longitudinal_slope_rad, double lateral_slope_rad,
                   const BekkerParams& params) const;
  // Same, with the per-track detail. Returns false (out untouched) for invalid input.
  bool sinkage(double longitudinal_slope_rad, double lateral_slope_rad, const BekkerParams& params,
               TrackSinkage& out) const;

  // Interpolated wheel loads N3..N6 for a track load W (N) and slope delta (rad).
  std::array<double, 4> wheel_loads(double track_load_n, double longitudinal_slope_rad) const;
  double cog_height_m() const { return cog_height_m_; }

 private:
  static constexpr int kMaxLoad = 32, kMaxSlope = 64;
  SinkageOptions opt_;
  double mass_kg_, gravity_, gauge_m_, width_m_, cog_height_m_;
  double load_min_n_, load_step_n_, slope_step_rad_;
  std::array<double, 4> lobe_width_m_{};  // a_left + a_right per road wheel (flat baseline)
  std::array<std::array<std::array<double, 4>, kMaxSlope>, kMaxLoad> table_{};
};

}  // namespace polibot::suspension
