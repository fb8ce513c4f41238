#include "polibot/suspension/xshaped.hpp"

#include <cmath>

#include "dogleg.hpp"

namespace polibot::suspension {
namespace {
constexpr double kLen = 1e-3, kForce = 10.0;
inline double fb(double a, double b) { return a + b - std::sqrt(a * a + b * b + 1e-12); }
const XShapedModel::Vector& scale() {
  static const XShapedModel::Vector s = [] {
    XShapedModel::Vector v;
    v << 0.1, 0.1, 1.0, 0.1, 0.1, 0.1, 0.1, 100, 100, 100, 100, 100;
    return v;
  }();
  return s;
}
}  // namespace

XShapedModel::Vector XShapedModel::initial_guess() const {
  Vector x;
  x << 0.5 * p_.first_to_last_m, p_.wheel_radius_m + p_.nominal_length_m, 0.0, p_.nominal_length_m,
      p_.nominal_length_m, p_.nominal_length_m, p_.nominal_length_m, 0.25 * p_.side_load_n,
      0.25 * p_.side_load_n, 0.25 * p_.side_load_n, 0.25 * p_.side_load_n, 50.0;
  return x;
}

bool XShapedModel::residual(const Vector& x, const TerrainProfile& terrain, double x_cp, Vector& r,
                            bool fix_tension, double tension_n) const {
  const double c = std::cos(x[2]), s = std::sin(x[2]);
  const double half = 0.5 * p_.first_to_last_m, R = p_.wheel_radius_m;
  auto body = [&](double bx, double bz) {
    return Vec2{x[0] + bx * c - bz * s, x[1] + bx * s + bz * c};
  };
  std::array<Vec2, 4> w;
  for (int i = 0; i < 4; ++i) w[i] = body(-half + i * p_.first_to_last_m / 3.0, -x[3 + i]);
  const double hz = -p_.nominal_length_m + p_.idler_height_m;
  const Vec2 front = body(-half - p_.idler_offset_m, hz), rear = body(half + p_.idler_offset_m, hz);
  const std::array<Vec2, 6> cen = {rear, front, w[0], w[1], w[2], w[3]};
  const std::array<double, 6> rad = {R, R, R, R, R, R};
  const TrackGeometry t = compute_track_loop(cen, rad);
  if (!t.valid) {
    r.setConstant(1e6);
    return false;
  }
  const double T = x[11];
  const Vec2 n{-s, c};            // elastic element axis (frame normal)
  r[0] = (w[0].x - x_cp) / kLen;  // D.1
  for (int i = 0; i < 4; ++i) {   // D.2-D.5
    const double gap = w[i].z - R - terrain.height_m(w[i].x);
    r[1 + i] = fb(gap / kLen, x[7 + i] / kForce);
  }
  r[5] = fix_tension ? (T - tension_n) / kForce : (t.length_m - p_.track_length_m) / kLen;  // D.6
  for (int i = 0; i < 4; ++i) {                 // D.7-D.10
    const int in_seg = 1 + i, out_seg = 2 + i;  // segments ending / starting at loop index 2+i
    auto dir = [&](int k) {
      const double dx = t.seg_end[k].x - t.seg_start[k].x, dz = t.seg_end[k].z - t.seg_start[k].z;
      const double l = std::hypot(dx, dz);
      return Vec2{dx / l, dz / l};
    };
    const Vec2 a = dir(in_seg), b = dir(out_seg);
    const double ftx = T * (-a.x + b.x), ftz = T * (-a.z + b.z);  // pulls of both segments
    const double L = x[3 + i];
    const SpringParams& sp = p_.spring;
    const double fel = (L <= sp.l_max_m)
                           ? sp.preload_n + sp.stiffness_n_per_m * (sp.l_max_m - L)
                           : sp.preload_n - 1e3 * sp.stiffness_n_per_m * (L - sp.l_max_m);
    r[6 + i] = (x[7 + i] * n.z + ftx * n.x + ftz * n.z - fel) / kForce;
  }
  r[10] = (x[7] + x[8] + x[9] + x[10] - p_.side_load_n) / kForce;  // D.11
  double m = -p_.side_load_n * (x[0] - w[0].x);                    // D.12 (G at the frame centre)
  for (int i = 1; i < 4; ++i) m += x[7 + i] * (w[i].x - w[0].x);
  r[11] = m;
  for (int i = 0; i < 12; ++i)
    if (!std::isfinite(r[i])) r[i] = 1e6;
  return true;
}

XShapedSolution XShapedModel::solve(const TerrainProfile& terrain, double x_cp, const Vector* start,
                                    Vector* out) const {
  Vector x = start ? *start : initial_guess();
  const auto res = [&](const Vector& v, Vector& r) { return residual(v, terrain, x_cp, r); };
  const auto jac = [&](const Vector& v, Eigen::Matrix<double, 12, 12>& j) {
    Vector rp, rm;
    for (int k = 0; k < 12; ++k) {
      const double h = (k < 7) ? 1e-6 : 1e-4;
      Vector a = v, b = v;
      a[k] += h;
      b[k] -= h;
      residual(a, terrain, x_cp, rp);
      residual(b, terrain, x_cp, rm);
      j.col(k) = (rp - rm) / (2 * h);
    }
  };
  const detail::DoglegResult d = detail::dogleg<12>(x, scale(), res, jac, 80, 1e-8);
  XShapedSolution s;
  s.x_g_m = x[0];
  s.z_g_m = x[1];
  s.theta_rad = x[2];
  double sum = 0.0;
  for (int i = 0; i < 4; ++i) {
    s.length_m[i] = x[3 + i];
    s.normal_n[i] = x[7 + i];
    sum += x[7 + i];
    if (x[7 + i] > 1e-3 * p_.side_load_n) ++s.n_contact;
  }
  const double mean = 0.25 * sum;
  double var = 0.0;
  for (int i = 0; i < 4; ++i) var += (s.normal_n[i] - mean) * (s.normal_n[i] - mean);
  s.sigma_n = mean > 0 ? std::sqrt(0.25 * var) / mean : 0.0;
  s.tension_n = x[11];
  s.residual_norm = d.residual_max;
  s.converged = d.converged;
  if (out) *out = x;
  return s;
}

bool XShapedModel::calibrate_track_length(double tension_n) {
  FlatTerrain flat;
  Vector x = initial_guess();
  const auto res = [&](const Vector& v, Vector& r) {
    return residual(v, flat, 0.0, r, true, tension_n);
  };
  const auto jac = [&](const Vector& v, Eigen::Matrix<double, 12, 12>& j) {
    Vector rp, rm;
    for (int k = 0; k < 12; ++k) {
      const double h = (k < 7) ? 1e-6 : 1e-4;
      Vector a = v, b = v;
      a[k] += h;
      b[k] -= h;
      residual(a, flat, 0.0, rp, true, tension_n);
      residual(b, flat, 0.0, rm, true, tension_n);
      j.col(k) = (rp - rm) / (2 * h);
    }
  };
  const detail::DoglegResult d = detail::dogleg<12>(x, scale(), res, jac, 80, 1e-9);
  if (!d.converged) return false;
  const double c = std::cos(x[2]), s = std::sin(x[2]);
  const double half = 0.5 * p_.first_to_last_m, R = p_.wheel_radius_m;
  auto body = [&](double bx, double bz) {
    return Vec2{x[0] + bx * c - bz * s, x[1] + bx * s + bz * c};
  };
  const double hz = -p_.nominal_length_m + p_.idler_height_m;
  std::array<Vec2, 6> cen = {body(half + p_.idler_offset_m, hz),
                             body(-half - p_.idler_offset_m, hz),
                             Vec2{},
                             Vec2{},
                             Vec2{},
                             Vec2{}};
  for (int i = 0; i < 4; ++i) cen[2 + i] = body(-half + i * p_.first_to_last_m / 3.0, -x[3 + i]);
  const TrackGeometry t = compute_track_loop(cen, {R, R, R, R, R, R});
  if (!t.valid) return false;
  p_.track_length_m = t.length_m;
  return true;
}

}  // namespace polibot::suspension
