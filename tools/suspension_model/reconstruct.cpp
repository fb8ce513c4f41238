#include "reconstruct.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <iomanip>
#include <sstream>
#include <stdexcept>

#include "polibot/suspension/model.hpp"

namespace polibot::suspension_tool {
using namespace polibot::suspension;

namespace {
constexpr double kDeg = M_PI / 180.0;
}

PolibotGeometry reconstruct(const PolibotGeometry& base, const DesignChoices& dc) {
  PolibotGeometry g = base;
  const SuspensionConfig& q = g.calibration_config;
  const double c = std::cos(q.theta_rad), s = std::sin(q.theta_rad);
  const double t1 = q.joint_rad[0], t2 = q.joint_rad[1], t3 = q.joint_rad[2], t4 = q.joint_rad[3];
  auto& d = g.d_m;
  const double H = dc.bogie_hinge_depth_mm * 1e-3, h2 = dc.arm_hinge_depth_mm * 1e-3;
  d[3] = dc.d3_mm * 1e-3;
  d[4] = h2 - d[3];
  d[5] = H - h2;
  d[1] = dc.d1_mm * 1e-3;
  d[2] = dc.fsa_hinge_ahead_mm * 1e-3 - d[1];
  d[14] = dc.d14_mm * 1e-3;
  g.alpha_rad[2] = dc.alpha2_deg * kDeg;
  g.alpha_rad[3] = dc.alpha3_deg * kDeg;
  // Bogie (B.6/B.7 on flat ground): theta2 + alpha1 = pi - theta1, d6 from Z_I = r5.
  g.alpha_rad[1] = M_PI - t1 - t2;
  d[6] = (q.z_a_m - H * c - g.wheel_radius_m[5]) / std::cos(t1);
  // RSA (B.4/B.8): Z_M = r6 and X_M = X_P + first_to_last: linear in e = d14 + d15 and d9.
  {
    Eigen::Matrix2d a;
    Eigen::Vector2d b;
    a << s, -std::cos(t3), c, std::sin(t3);
    b << g.wheel_radius_m[6] - q.z_a_m + h2 * c, g.first_to_last_road_wheel_m - q.x_a_m - h2 * s;
    const Eigen::Vector2d e_d9 = a.partialPivLu().solve(b);
    d[15] = e_d9[0] - d[14];
    d[9] = e_d9[1];
  }
  // FSA (B.1/B.5): S from d11 along theta4+alpha3, then d13 and alpha4 from S->P.
  {
    const double sx = q.x_a_m + h2 * s - (d[1] + d[2]) * c - d[11] * std::sin(t4 + g.alpha_rad[3]);
    const double sz = q.z_a_m - h2 * c - (d[1] + d[2]) * s + d[11] * std::cos(t4 + g.alpha_rad[3]);
    const double px = 0.0 - sx, pz = g.wheel_radius_m[3] - sz;  // S->P
    d[13] = std::hypot(px, pz);
    const double qang = std::atan2(px, -pz);  // (sin q, -cos q) = S->P / d13
    g.alpha_rad[4] = t4 + g.alpha_rad[3] - qang;
  }
  // Idler offset d12: the track length at the calibration configuration (1-D scan + bisection).
  auto root = [](auto&& fun, double lo, double hi, double step, double& out) {
    double a = lo, fa = fun(a);
    for (double b = lo + step; b <= hi + 1e-12; b += step) {
      const double fb = fun(b);
      if (std::isfinite(fa) && std::isfinite(fb) && (fa <= 0.0) != (fb <= 0.0)) {
        double x0 = a, x1 = b, f0 = fa;
        for (int i = 0; i < 60; ++i) {
          const double xm = 0.5 * (x0 + x1), fm = fun(xm);
          if ((fm <= 0.0) == (f0 <= 0.0)) {
            x0 = xm;
            f0 = fm;
          } else {
            x1 = xm;
          }
        }
        out = 0.5 * (x0 + x1);
        if (std::fabs(fun(out)) < 1e-7) return true;  // a real root, not a jump
      }
      a = b;
      fa = fb;
    }
    return false;
  };
  d[7] = d[8] = d[10] = 0.05;  // placeholders (do not affect the track)
  auto track_err = [&](double v) {
    PolibotGeometry gg = g;
    gg.d_m[12] = v;
    const TrackGeometry t = compute_track(gg, thesis_frame_points(gg, q));
    return t.valid ? t.length_m - gg.track_length_m : std::nan("");
  };
  if (!root(track_err, 0.0, 0.6, 0.002, d[12]))
    throw std::runtime_error("reconstruct: no idler offset d12 closes the track length");
  // Wheel loads: sum N = W, moments about P, bogie share (N4 = N5 by the bogie symmetry at the
  // calibration point, theta2 + alpha1 = pi - theta1).
  const ThesisPoints p0 = thesis_frame_points(g, q);
  const double W = g.side_weight_n();
  const double nb = 0.5 * dc.bogie_load_share * W;
  const double xp = p0[kPointP].x, xg = p0[kPointG].x;
  // N3 + N6 = W - 2 nb ; N6 (X_M - X_P) = W (X_G - X_P) - nb (X_K + X_I - 2 X_P)
  const double n6 =
      (W * (xg - xp) - nb * (p0[kPointK].x + p0[kPointI].x - 2 * xp)) / (p0[kPointM].x - xp);
  const double n3 = W - 2 * nb - n6;
  if (!(n3 > 0.0 && n6 > 0.0 && nb > 0.0))
    throw std::runtime_error("reconstruct: bogie share gives a negative wheel load");
  FlatTerrain flat;
  ModelInputs in;
  in.terrain = &flat;
  ModelVector x = ModelVector::Zero();
  x[kXA] = q.x_a_m;
  x[kZA] = q.z_a_m;
  x[kTheta] = q.theta_rad;
  for (int i = 0; i < 4; ++i) x[kTheta1 + i] = q.joint_rad[i];
  x[kT1] = x[kT2] = g.calibration_pretension_n;
  x[kN3] = n3;
  x[kN4] = x[kN5] = nb;
  x[kN6] = n6;
  // Spring i: its arm's moment equation is affine in F_el,i -> F_el,i(lever); then the lever
  // where the geometric length equals Eq. 3.38.
  const int lever_key[3] = {7, 8, 10};
  const int arm_eq[3] = {11, 12, 9};  // BRA, RSA, FSA rows of the residual
  for (int i = 0; i < 3; ++i) {
    auto len_err = [&](double lever) {
      PolibotGeometry gg = g;
      gg.d_m[lever_key[i]] = lever;
      SuspensionModel m(gg);
      ModelVector x0 = x, x1 = x, r0, r1;
      x0[kFel1 + i] = 0.0;
      x1[kFel1 + i] = 1.0;
      m.residual(x0, in, r0);
      m.residual(x1, in, r1);
      const double slope = r1[arm_eq[i]] - r0[arm_eq[i]];
      if (std::fabs(slope) < 1e-12) return std::nan("");
      const double f = -r0[arm_eq[i]] / slope;
      const SpringParams& sp = gg.spring[i];
      if (!(f > sp.preload_n)) return std::nan("");  // the spring must be active at the baseline
      const double len = spring_lengths(thesis_frame_points(gg, q))[i];
      if (len < 0.5 * sp.l_max_m) return std::nan("");  // keep to a plausible working range
      return len - (sp.l_max_m - (f - sp.preload_n) / sp.stiffness_n_per_m);
    };
    if (!root(len_err, 0.005, 0.4, 0.001, d[lever_key[i]]))
      throw std::runtime_error("reconstruct: no lever closes spring S" + std::to_string(i + 1));
  }
  return g;
}

std::string geometry_yaml_blocks(const PolibotGeometry& g) {
  std::ostringstream o;
  o << std::fixed << std::setprecision(3) << "dimensions_mm:\n";
  for (int i = 1; i <= 15; ++i) o << "  d" << i << ": " << g.d_m[i] * 1e3 << "\n";
  o << "angles_deg:\n";
  for (int i = 1; i <= 4; ++i) o << "  alpha" << i << ": " << g.alpha_rad[i] / kDeg << "\n";
  return o.str();
}

}  // namespace polibot::suspension_tool
