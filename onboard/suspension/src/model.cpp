#include "polibot/suspension/model.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <unsupported/Eigen/NonLinearOptimization>

#include "dogleg.hpp"

namespace polibot::suspension {
namespace {

// Residual units: lengths in mm, forces in 10 N, moments in N m (comparable magnitudes).
constexpr double kLenUnit = 1e-3;
constexpr double kForceUnit = 10.0;
constexpr double kInvalidResidual = 1e6;

// Scale of each unknown for the trust region (solver works on x / scale).
const ModelVector& unknown_scale() {
  static const ModelVector s = [] {
    ModelVector v;
    v << 0.1, 0.1, 1.0, 1.0, 1.0, 1.0, 1.0,  // X_A, Z_A (m), angles (rad)
        100.0, 100.0,                        // T1, T2
        100.0, 100.0, 100.0, 100.0,          // F3..F6
        100.0, 100.0, 100.0, 100.0,          // N3..N6
        1.0,                                 // k_c
        100.0, 100.0, 100.0;                 // F_el
    return v;
  }();
  return s;
}

inline double moment(const Vec2& o, const Vec2& p, double fx, double fz) {
  return (p.x - o.x) * fz - (p.z - o.z) * fx;  // counter-clockwise positive (X right, Z up)
}
inline Vec2 unit(const Vec2& from, const Vec2& to) {
  const double dx = to.x - from.x, dz = to.z - from.z;
  const double n = std::hypot(dx, dz);
  return {dx / n, dz / n};
}
// Fischer-Burmeister complementarity, slightly smoothed at the origin.
inline double fischer_burmeister(double a, double b) {
  return a + b - std::sqrt(a * a + b * b + 1e-12);
}

// Eq. 3.38: length of spring i under force F (rigid at L_max below the preload).
inline double spring_law_length(const SpringParams& s, double f) {
  return s.l_max_m - std::max(0.0, f - s.preload_n) / s.stiffness_n_per_m;
}

struct Kinematics {
  bool valid = false;
  ThesisPoints p;
  TrackGeometry track;
  std::array<Vec2, 4> cp{};     // contact points CP3..CP6 (lowest wheel points)
  std::array<double, 4> gap{};  // Z_CPi - f_te(X_CPi)
  std::array<double, 3> spring_len{};
  std::array<Vec2, 3> spring_dir{};  // S1: unit(H-J) (force on H), S2: unit(L-C), S3: unit(N-B)
  std::array<Vec2, 6> seg_dir{};     // unit(seg_end - seg_start)
};

void compute_kinematics(const PolibotGeometry& g, const ModelVector& x, const ModelInputs& in,
                        Kinematics& k) {
  SuspensionConfig q;
  q.x_a_m = x[kXA];
  q.z_a_m = x[kZA];
  q.theta_rad = x[kTheta];
  for (int i = 0; i < 4; ++i) q.joint_rad[i] = x[kTheta1 + i];
  k.p = thesis_frame_points(g, q);
  k.track = compute_track(g, k.p);
  k.valid = k.track.valid;
  const int wheel[4] = {kPointP, kPointK, kPointI, kPointM};
  for (int i = 0; i < 4; ++i) {
    const Vec2& c = k.p[wheel[i]];
    k.cp[i] = {c.x, c.z - g.wheel_radius_m[3 + i]};
    k.gap[i] = k.cp[i].z - in.terrain->height_m(k.cp[i].x);
    if (!std::isfinite(k.gap[i])) k.valid = false;
  }
  k.spring_len = spring_lengths(k.p);
  k.spring_dir[0] = unit(k.p[kPointJ], k.p[kPointH]);
  k.spring_dir[1] = unit(k.p[kPointC], k.p[kPointL]);
  k.spring_dir[2] = unit(k.p[kPointB], k.p[kPointN]);
  for (int s = 0; s < 6; ++s) k.seg_dir[s] = unit(k.track.seg_start[s], k.track.seg_end[s]);
  for (int i = 0; i < 3; ++i)
    if (!(k.spring_len[i] > 1e-6)) k.valid = false;
}

double side_load(const PolibotGeometry& g, const ModelInputs& in) {
  return in.side_load_n >= 0.0 ? in.side_load_n : g.side_weight_n();
}

// The 21 equations given the kinematics (cheap; affine in the forces except FB and Eq. 3.38).
void assemble(const PolibotGeometry& g, const Kinematics& k, const ModelVector& x,
              const ModelInputs& in, bool unilateral_track, ModelVector& r) {
  if (!k.valid) {
    r.setConstant(kInvalidResidual);
    return;
  }
  const double W = side_load(g, in);
  const double wx = W * std::sin(in.slope_rad), wz = -W * std::cos(in.slope_rad);
  const double t1 = x[kT1], t2 = x[kT2];
  const double F[4] = {x[kF3], x[kF4], x[kF5], x[kF6]};
  const double N[4] = {x[kN3], x[kN4], x[kN5], x[kN6]};
  const double fsum = F[0] + F[1] + F[2] + F[3];
  const auto& p = k.p;

  // External contact force on each wheel's free body: ground (N_i up, F_i forward = -X) at the
  // lowest wheel point, or for the wall climb the wall force on the idler (N3 +X, F3 +Z).
  std::array<Vec2, 4> at = k.cp;
  std::array<Vec2, 4> force;
  for (int i = 0; i < 4; ++i) force[i] = {-F[i], N[i]};
  const bool wall = in.wall();
  if (wall) {
    at[0] = {p[kPointO].x - g.wheel_radius_m[2], p[kPointO].z};
    force[0] = {N[0], F[0]};
    r[0] = (at[0].x - in.wall_x_m) / kLenUnit;
    r[1] = (p[kPointO].z - in.wall_idler_z_m) / kLenUnit;
  } else {
    r[0] = (p[kPointP].x - in.x_cp3_m) / kLenUnit;                      // 3.29
    r[1] = fischer_burmeister(k.gap[0] / kLenUnit, N[0] / kForceUnit);  // 3.30
  }
  for (int i = 1; i < 4; ++i)  // 3.31-3.33
    r[1 + i] = fischer_burmeister(k.gap[i] / kLenUnit, N[i] / kForceUnit);
  // 3.34. Thesis: an equality (the track may then carry a negative, i.e. non-physical, tension,
  // reported as a detracking risk). Optional unilateral form: the track cannot push, so either
  // L_track = L_nom with T2 >= 0, or it is slack (T2 = 0, L_track <= L_nom).
  if (unilateral_track)
    r[5] = fischer_burmeister((g.track_length_m - k.track.length_m) / kLenUnit, t2 / kForceUnit);
  else
    r[5] = (k.track.length_m - g.track_length_m) / kLenUnit;
  double fx = wx + in.resistance_n, fz = wz;
  for (int i = 0; i < 4; ++i) {
    fx += force[i].x;
    fz += force[i].z;
  }
  r[6] = -fx / kForceUnit;  // C.1
  r[7] = fz / kForceUnit;   // C.2
  // C.3: external forces about P (contact loads, weight and F_res at G).
  double m = moment(p[kPointP], p[kPointG], wx + in.resistance_n, wz);
  for (int i = 0; i < 4; ++i) m += moment(p[kPointP], at[i], force[i].x, force[i].z);
  r[8] = m;

  // Track tension per segment: T2 up to W3, then growing by the F_i picked up under each wheel.
  const double tseg[6] = {t2, t2, t2 + F[0], t2 + F[0] + F[1], t2 + F[0] + F[1] + F[2], t1};
  auto seg_on_start = [&](const Vec2& o, int s) {  // pull of segment s on its first wheel
    return moment(o, k.track.seg_start[s], tseg[s] * k.seg_dir[s].x, tseg[s] * k.seg_dir[s].z);
  };
  auto seg_on_end = [&](const Vec2& o, int s) {  // pull of segment s on its second wheel
    return moment(o, k.track.seg_end[s], -tseg[s] * k.seg_dir[s].x, -tseg[s] * k.seg_dir[s].z);
  };
  const double fs1 = x[kFel1], fs2 = x[kFel2], fs3 = x[kFel3];
  // C.7: FSA + W2 + W3 about D (segment W2-W3 is internal).
  {
    const Vec2& o = p[kPointD];
    r[9] = moment(o, at[0], force[0].x, force[0].z) + seg_on_end(o, 0) + seg_on_start(o, 2) +
           moment(o, p[kPointN], fs3 * k.spring_dir[2].x, fs3 * k.spring_dir[2].z);
  }
  // C.5: BFA + W4 about F; S1 pushes J away from H.
  {
    const Vec2& o = p[kPointF];
    r[10] = moment(o, at[1], force[1].x, force[1].z) + seg_on_end(o, 2) + seg_on_start(o, 3) +
            moment(o, p[kPointJ], -fs1 * k.spring_dir[0].x, -fs1 * k.spring_dir[0].z);
  }
  // C.4: BRA + W5 about F.
  {
    const Vec2& o = p[kPointF];
    r[11] = moment(o, at[2], force[2].x, force[2].z) + seg_on_end(o, 3) + seg_on_start(o, 4) +
            moment(o, p[kPointH], fs1 * k.spring_dir[0].x, fs1 * k.spring_dir[0].z);
  }
  // C.6: RSA + W6 about E.
  {
    const Vec2& o = p[kPointE];
    r[12] = moment(o, at[3], force[3].x, force[3].z) + seg_on_end(o, 4) + seg_on_start(o, 5) +
            moment(o, p[kPointL], fs2 * k.spring_dir[1].x, fs2 * k.spring_dir[1].z);
  }
  r[13] = (fsum - (t1 - t2)) / kForceUnit;                                      // C.8
  for (int i = 0; i < 4; ++i) r[14 + i] = (F[i] - x[kKc] * N[i]) / kForceUnit;  // 3.37
  const double fs[3] = {fs1, fs2, fs3};
  for (int i = 0; i < 3; ++i)  // 3.38
    r[18 + i] = (k.spring_len[i] - spring_law_length(g.spring[i], fs[i])) / kLenUnit;
  for (int i = 0; i < kNumUnknowns; ++i)
    if (!std::isfinite(r[i])) r[i] = kInvalidResidual;
}

}  // namespace

bool SampledTerrain::set(double x0_m, double dx_m, const double* heights_m, int n) {
  if (n < 2 || n > kMaxSamples || !(dx_m > 0.0) || !std::isfinite(x0_m)) return false;
  for (int i = 0; i < n; ++i)
    if (!std::isfinite(heights_m[i])) return false;
  for (int i = 0; i < n; ++i) h_[i] = heights_m[i];
  x0_ = x0_m;
  dx_ = dx_m;
  n_ = n;
  return true;
}

double SampledTerrain::height_m(double x) const {
  if (n_ < 2) return 0.0;
  const double u = (x - x0_) / dx_;
  if (!(u > 0.0)) return h_[0];
  if (u >= n_ - 1) return h_[n_ - 1];
  const int i = static_cast<int>(u);
  const double f = u - i;
  return h_[i] + f * (h_[i + 1] - h_[i]);
}

bool inputs_valid(const ModelInputs& in) {
  if (in.wall() && !std::isfinite(in.wall_idler_z_m)) return false;
  return in.terrain != nullptr && std::isfinite(in.x_cp3_m) && std::isfinite(in.slope_rad) &&
         std::fabs(in.slope_rad) < 1.5 && std::isfinite(in.resistance_n) &&
         std::isfinite(in.side_load_n) && std::isfinite(in.terrain->height_m(in.x_cp3_m));
}

SuspensionModel::SuspensionModel(const PolibotGeometry& geometry) : geom_(geometry) {}

bool SuspensionModel::residual(const ModelVector& x, const ModelInputs& in, ModelVector& r) const {
  Kinematics k;
  compute_kinematics(geom_, x, in, k);
  assemble(geom_, k, x, in, opts_.unilateral_track, r);
  return k.valid;
}

void SuspensionModel::jacobian(const ModelVector& x, const ModelInputs& in, ModelJacobian& jac,
                               bool central) const {
  Kinematics k0, k1;
  compute_kinematics(geom_, x, in, k0);
  ModelVector r0, rp, rm;
  assemble(geom_, k0, x, in, opts_.unilateral_track, r0);
  // Kinematic columns: the expensive part (points, track, terrain), steps ~ sqrt(eps) or
  // cbrt(eps) relative to the natural size (0.1 m, 1 rad).
  for (int j = 0; j < kTheta4 + 1; ++j) {
    const double h = central ? 2e-6 : 2e-8;
    ModelVector xp = x;
    xp[j] += h;
    compute_kinematics(geom_, xp, in, k1);
    assemble(geom_, k1, xp, in, opts_.unilateral_track, rp);
    if (central) {
      ModelVector xm = x;
      xm[j] -= h;
      compute_kinematics(geom_, xm, in, k1);
      assemble(geom_, k1, xm, in, opts_.unilateral_track, rm);
      jac.col(j) = (rp - rm) / (2.0 * h);
    } else {
      jac.col(j) = (rp - r0) / h;
    }
  }
  // Force columns: kinematics unchanged; exact for the affine equations.
  for (int j = kTheta4 + 1; j < kNumUnknowns; ++j) {
    const double h = (j == kKc) ? 1e-7 : 1e-5;
    ModelVector xp = x, xm = x;
    xp[j] += h;
    xm[j] -= h;
    assemble(geom_, k0, xp, in, opts_.unilateral_track, rp);
    assemble(geom_, k0, xm, in, opts_.unilateral_track, rm);
    jac.col(j) = (rp - rm) / (2.0 * h);
  }
}

ModelVector SuspensionModel::initial_guess(const ModelInputs& in) const {
  const SuspensionConfig& c = geom_.calibration_config;
  const ThesisPoints p = thesis_frame_points(geom_, c);
  const double W = side_load(geom_, in);
  const double h = (in.terrain != nullptr) ? in.terrain->height_m(in.x_cp3_m) : 0.0;
  ModelVector x = ModelVector::Zero();
  x[kXA] = c.x_a_m + (in.x_cp3_m - p[kPointP].x);
  x[kZA] = c.z_a_m + (std::isfinite(h) ? h : 0.0);
  x[kTheta] = c.theta_rad;
  for (int i = 0; i < 4; ++i) x[kTheta1 + i] = c.joint_rad[i];
  x[kT1] = x[kT2] = geom_.calibration_pretension_n;
  for (int i = 0; i < 4; ++i) x[kN3 + i] = 0.25 * W;
  const auto len = spring_lengths(p);
  for (int i = 0; i < 3; ++i) {
    const SpringParams& s = geom_.spring[i];
    x[kFel1 + i] = s.preload_n + std::max(0.0, s.l_max_m - len[i]) * s.stiffness_n_per_m;
  }
  return x;
}

ModelVector SuspensionModel::pack(const SuspensionSolution& s) {
  ModelVector x;
  x[kXA] = s.config.x_a_m;
  x[kZA] = s.config.z_a_m;
  x[kTheta] = s.config.theta_rad;
  for (int i = 0; i < 4; ++i) x[kTheta1 + i] = s.config.joint_rad[i];
  x[kT1] = s.t1_n;
  x[kT2] = s.t2_n;
  for (int i = 0; i < 4; ++i) {
    x[kF3 + i] = s.tangential_n[i];
    x[kN3 + i] = s.normal_n[i];
  }
  x[kKc] = s.k_c;
  for (int i = 0; i < 3; ++i) x[kFel1 + i] = s.spring_force_n[i];
  return x;
}

SuspensionSolution SuspensionModel::unpack(const ModelVector& x, const ModelInputs& in) const {
  SuspensionSolution s;
  s.config.x_a_m = x[kXA];
  s.config.z_a_m = x[kZA];
  s.config.theta_rad = x[kTheta];
  for (int i = 0; i < 4; ++i) s.config.joint_rad[i] = x[kTheta1 + i];
  s.t1_n = x[kT1];
  s.t2_n = x[kT2];
  double nsum = 0.0;
  for (int i = 0; i < 4; ++i) {
    s.tangential_n[i] = x[kF3 + i];
    s.normal_n[i] = x[kN3 + i];
    nsum += x[kN3 + i];
  }
  s.k_c = x[kKc];
  for (int i = 0; i < 3; ++i) s.spring_force_n[i] = x[kFel1 + i];
  const ThesisPoints p = thesis_frame_points(geom_, s.config);
  s.spring_length_m = spring_lengths(p);
  const double threshold = 1e-3 * side_load(geom_, in);
  s.n_contact = 0;
  for (int i = 0; i < 4; ++i)
    if (s.normal_n[i] > threshold) ++s.n_contact;
  const double mean = 0.25 * nsum;  // Eq. 4.2
  double var = 0.0;
  for (int i = 0; i < 4; ++i) var += (s.normal_n[i] - mean) * (s.normal_n[i] - mean);
  s.sigma_n = (mean > 0.0) ? std::sqrt(0.25 * var) / mean : 0.0;  // Eq. 4.1
  return s;
}

SuspensionSolution SuspensionModel::solve_warm(const ModelInputs& in,
                                               const ModelVector& start) const {
  SuspensionSolution fail;
  fail.status = SolverStatus::kInvalidInput;
  if (!inputs_valid(in) || !start.allFinite()) return fail;
  ModelVector x = start;
  const auto res = [&](const ModelVector& v, ModelVector& r) { return residual(v, in, r); };
  const auto jac = [&](const ModelVector& v, ModelJacobian& j) {
    jacobian(v, in, j, opts_.central_differences);
  };
  const detail::DoglegResult d = detail::dogleg<kNumUnknowns>(
      x, unknown_scale(), res, jac, opts_.max_iterations, opts_.tolerance);
  SuspensionSolution s = unpack(x, in);
  s.iterations = d.iterations;
  s.residual_norm = d.residual_max;
  s.status = d.converged ? SolverStatus::kConverged : SolverStatus::kNotConverged;
  return s;
}

namespace {
// Functor for Eigen's HybridNonLinearSolver (hybrj) in scaled unknowns.
struct HybridFunctor {
  const SuspensionModel* model;
  const ModelInputs* in;
  int operator()(const Eigen::VectorXd& z, Eigen::VectorXd& fvec) const {
    const ModelVector x = unknown_scale().cwiseProduct(ModelVector(z));
    ModelVector r;
    model->residual(x, *in, r);
    fvec = r;
    return 0;
  }
  int df(const Eigen::VectorXd& z, Eigen::MatrixXd& fjac) const {
    const ModelVector x = unknown_scale().cwiseProduct(ModelVector(z));
    ModelJacobian j;
    model->jacobian(x, *in, j, true);
    fjac = j * unknown_scale().asDiagonal();
    return 0;
  }
};
}  // namespace

SuspensionSolution SuspensionModel::solve(const ModelInputs& in, const ModelVector* start) const {
  if (!inputs_valid(in)) {
    SuspensionSolution s;
    s.status = SolverStatus::kInvalidInput;
    return s;
  }
  const ModelVector x0 = (start != nullptr && start->allFinite()) ? *start : initial_guess(in);
  SuspensionSolution s = solve_warm(in, x0);
  if (s.ok()) return s;
  // Eigen's trust-region hybrid method (Powell, MINPACK hybrj) from the same start.
  {
    HybridFunctor fun{this, &in};
    Eigen::HybridNonLinearSolver<HybridFunctor> solver(fun);
    solver.parameters.maxfev = 400;
    solver.parameters.xtol = 1e-12;
    Eigen::VectorXd z = ModelVector(x0.cwiseQuotient(unknown_scale()));
    solver.solve(z);
    const ModelVector x = unknown_scale().cwiseProduct(ModelVector(z));
    SuspensionSolution h = solve_warm(in, x);  // polish to the common tolerance
    h.iterations += static_cast<int>(solver.nfev);
    if (h.ok()) return h;
  }
  // Continuation on the terrain height from flat ground (same X_CP3, slope, load).
  ModelVector x = initial_guess(in);
  const int steps = 10;
  SuspensionSolution c;
  for (int k = 0; k <= steps; ++k) {
    const ScaledTerrain scaled(*in.terrain, static_cast<double>(k) / steps);
    ModelInputs ik = in;
    ik.terrain = &scaled;
    c = solve_warm(ik, x);
    if (!c.ok()) break;
    x = pack(c);
  }
  if (c.ok()) return c;
  return s;
}

}  // namespace polibot::suspension
