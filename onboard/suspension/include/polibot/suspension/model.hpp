#pragma once
// Quasi-static inverse kinematic model of one Polibot side (thesis 3.2.2, App. B and C).
//
// 21 unknowns (Table 3.9 + Table 3.10):
//   x = [X_A, Z_A, theta, theta1..theta4, T1, T2, F3..F6, N3..N6, k_c, F_el1..F_el3]
// 21 equations:
//   3.29            X_P = X_CP3
//   3.30-3.33       wheel i touches the terrain at its lowest point, written as the
//                   complementarity  gap_i >= 0, N_i >= 0, gap_i * N_i = 0  (Fischer-Burmeister)
//                   so that a road wheel may lift off (n_cont < 4, section 4.2.2)
//   3.34 / B.24     L_track = L_nom (with B.27-B.28 and the 2*pi wrap, see geometry.hpp);
//                   optionally unilateral (slack track), SolverOptions::unilateral_track
//   C.1             sum F_i = F_res + W sin(delta)      (delta: longitudinal slope, gravity tilt)
//   C.2             sum N_i = W cos(delta)
//   C.3             moments of the external forces about P
//   C.4-C.7         moments on BRA, BFA (about F), RSA (about E), FSA (about D) of the wheel
//                   loads, the spring forces and the track tensions at the tangency points
//   C.8             sum F_i = T1 - T2
//   3.37            F_i = k_c N_i (4 equations)
//   3.38            L_i(q) = spring length at F_el,i (3 equations, rigid below the preload)
// The free bodies of C.4-C.7 include the piece of track wrapped around their wheels, so the
// tangential loads F_i enter through the track tension, which grows from T2 behind W3 to T1 in
// front of the sprocket by the F_i picked up on the way (C.8 is its balance).
//
// Solvers: solve_warm() is a Powell dogleg trust-region on fixed-size Eigen types (no heap: the
// Eigen unsupported solvers allocate a QR per iteration); solve() first tries it and then falls
// back to Eigen's HybridNonLinearSolver (MINPACK hybrj, same Jacobian) and to a continuation on
// the terrain height. The Jacobian is finite-differenced with per-variable steps on the expensive
// kinematic part (7 DoF columns, forward or central) and is exact for the 14 force columns
// (the equations are affine in the forces except the complementarity and Eq. 3.38 kinks).
// Units: m, rad, N. Frames: thesis frame of geometry.hpp.
#include <Eigen/Core>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>

#include "polibot/suspension/geometry.hpp"

namespace polibot::suspension {

constexpr int kNumUnknowns = 21;
using ModelVector = Eigen::Matrix<double, kNumUnknowns, 1>;
using ModelJacobian = Eigen::Matrix<double, kNumUnknowns, kNumUnknowns>;

// Index of each unknown in ModelVector.
enum UnknownIndex : int {
  kXA = 0,
  kZA,
  kTheta,
  kTheta1,
  kTheta2,
  kTheta3,
  kTheta4,
  kT1,
  kT2,
  kF3,
  kF4,
  kF5,
  kF6,
  kN3,
  kN4,
  kN5,
  kN6,
  kKc,
  kFel1,
  kFel2,
  kFel3
};

// Terrain elevation function Z = f_te(X) (Eq. 3.28), thesis frame, m. Implementations must be
// pure and allocation-free (height_m is called many times per solve).
class TerrainProfile {
 public:
  virtual ~TerrainProfile() = default;
  virtual double height_m(double x_m) const = 0;
};

class FlatTerrain final : public TerrainProfile {
 public:
  explicit FlatTerrain(double h0_m = 0.0) : h0_(h0_m) {}
  double height_m(double) const override { return h0_; }

 private:
  double h0_;
};

// A rectangular obstacle of height h on [x0, x1] over flat ground at 0 (Table 4.9, Fig. 4.17).
class BoxObstacleTerrain final : public TerrainProfile {
 public:
  BoxObstacleTerrain(double x0_m, double x1_m, double height_m)
      : x0_(x0_m), x1_(x1_m), h_(height_m) {}
  double height_m(double x) const override { return (x >= x0_ && x <= x1_) ? h_ : 0.0; }

 private:
  double x0_, x1_, h_;
};

// Heights sampled on a regular grid along X (fixed capacity, no allocation), linear in between,
// clamped at the ends. Used by the onboard process for the profile under each track.
class SampledTerrain final : public TerrainProfile {
 public:
  static constexpr int kMaxSamples = 128;
  // Returns false (and keeps the old profile) for n < 2, n > kMaxSamples, dx <= 0 or NaN.
  bool set(double x0_m, double dx_m, const double* heights_m, int n);
  double height_m(double x) const override;
  int size() const { return n_; }

 private:
  std::array<double, kMaxSamples> h_{};
  double x0_ = 0.0, dx_ = 1.0;
  int n_ = 0;
};

// Scales another profile by lambda (continuation from flat ground).
class ScaledTerrain final : public TerrainProfile {
 public:
  ScaledTerrain(const TerrainProfile& base, double lambda) : base_(base), lambda_(lambda) {}
  double height_m(double x) const override { return lambda_ * base_.height_m(x); }

 private:
  const TerrainProfile& base_;
  double lambda_;
};

struct ModelInputs {
  const TerrainProfile* terrain = nullptr;  // required
  double x_cp3_m = 0.0;                     // X_CP3 (Eq. 3.29)
  double slope_rad = 0.0;     // delta: longitudinal slope; > 0 nose up (front higher),
                              // gravity tilted in the thesis frame (section 3.3.4)
  double resistance_n = 0.0;  // F_res, motion resistance (acts at G, rearward)
  double side_load_n = -1.0;  // W on this track; < 0: half the robot weight
  // Wall climb (Fig. 4.9): when wall_x_m is finite, the idler W2 presses on a vertical wall at
  // X = wall_x_m (ahead of the robot, i.e. smaller X) with its centre at Z = wall_idler_z_m.
  // Eqs. 3.29/3.30 are replaced by X_O - r2 = wall_x_m and Z_O = wall_idler_z_m, and the W3
  // slots of the unknowns carry the wall contact instead (W3 is off the ground once the idler
  // climbs): N3 = wall normal force (+X), F3 = wall tangential force (+Z) with F3 = k_c N3.
  double wall_x_m = std::numeric_limits<double>::quiet_NaN();
  double wall_idler_z_m = 0.0;
  bool wall() const { return std::isfinite(wall_x_m); }
};

enum class SolverStatus : int8_t { kConverged = 0, kNotConverged = 1, kInvalidInput = 2 };

struct SuspensionSolution {
  SuspensionConfig config;                  // X_A, Z_A, theta, theta1..theta4
  double t1_n = 0.0, t2_n = 0.0;            // track tensions (tight, slack side)
  std::array<double, 4> tangential_n{};     // F3..F6
  std::array<double, 4> normal_n{};         // N3..N6
  double k_c = 0.0;                         // F_i / N_i
  std::array<double, 3> spring_force_n{};   // F_el,1..3 (compression > 0)
  std::array<double, 3> spring_length_m{};  // L_1..L_3
  int n_contact = 0;                        // road wheels with N_i > contact threshold
  double sigma_n = 0.0;                     // Eq. 4.1, normalised (dimensionless)
  double residual_norm = 0.0;               // max |scaled residual| (mm, 10 N, N m units)
  int iterations = 0;
  SolverStatus status = SolverStatus::kNotConverged;
  bool ok() const { return status == SolverStatus::kConverged; }
};

struct SolverOptions {
  int max_iterations = 60;
  double tolerance = 1e-8;  // on the max-norm of the scaled residual
  bool central_differences = false;
  // false: Eq. 3.34 as the thesis writes it (equality); true: the track may go slack.
  bool unilateral_track = false;
};

class SuspensionModel {
 public:
  explicit SuspensionModel(const PolibotGeometry& geometry);
  const PolibotGeometry& geometry() const { return geom_; }
  // Replace the geometry (sweeps over d11, L_nom, mass); keeps options.
  void set_geometry(const PolibotGeometry& geometry) { geom_ = geometry; }
  SolverOptions& options() { return opts_; }

  // Scaled residual F(x) (physical x). Returns false when the kinematics are undefined at x
  // (overlapping wheels, NaN); r is then filled with a large value. No allocation.
  bool residual(const ModelVector& x, const ModelInputs& in, ModelVector& r) const;
  // dF/dx (physical x), finite differences as described above. No allocation.
  void jacobian(const ModelVector& x, const ModelInputs& in, ModelJacobian& jac,
                bool central) const;

  // A starting point: the calibration configuration shifted onto the terrain, with the
  // calibration pretension and an even load split.
  ModelVector initial_guess(const ModelInputs& in) const;
  static ModelVector pack(const SuspensionSolution& s);
  SuspensionSolution unpack(const ModelVector& x, const ModelInputs& in) const;

  // Real-time path: dogleg from `start` (e.g. the previous solution). No allocation, no throw.
  SuspensionSolution solve_warm(const ModelInputs& in, const ModelVector& start) const;
  // Robust path (tools, init): warm dogleg, then Eigen HybridNonLinearSolver, then continuation
  // on the terrain height from flat ground. May allocate. start == nullptr: initial_guess().
  SuspensionSolution solve(const ModelInputs& in, const ModelVector* start = nullptr) const;

 private:
  PolibotGeometry geom_;
  SolverOptions opts_;
};

// Validation helpers (also used by tests): true when every input is finite and usable.
bool inputs_valid(const ModelInputs& in);

}  // namespace polibot::suspension
