#include "polibot/sim/vehicle_geometry.hpp"

#include <cmath>

#include "polibot/core/params.hpp"

namespace polibot::sim {
namespace {
constexpr double kMm = 1e-3;
constexpr double kDeg = M_PI / 180.0;
struct V {
  double x, z;
};
V add(V a, V b) { return {a.x + b.x, a.z + b.z}; }
V mul(V a, double s) { return {a.x * s, a.z * s}; }
}  // namespace

VehicleGeometry load_vehicle_geometry(const std::string& path) {
  core::ParamReader r = core::ParamReader::from_file(path);
  core::ParamReader dim = r.child("dimensions_mm");
  double d[16] = {};
  for (int i = 1; i <= 15; ++i) d[i] = dim.get_double("d" + std::to_string(i), -2000, 2000) * kMm;
  dim.finish();
  core::ParamReader ang = r.child("angles_deg");
  const double a1 = ang.get_double("alpha1", -360, 360) * kDeg;
  const double a2 = ang.get_double("alpha2", -360, 360) * kDeg;
  const double a3 = ang.get_double("alpha3", -360, 360) * kDeg;
  const double a4 = ang.get_double("alpha4", -360, 360) * kDeg;
  ang.finish();
  core::ParamReader rad = r.child("wheel_radius_mm");
  VehicleGeometry g;
  for (int i = 0; i < 6; ++i) g.radius_m[i] = rad.get_double("r" + std::to_string(i + 1), 1, 500) * kMm;
  rad.finish();
  core::ParamReader springs = r.child("springs");
  const char* names[3] = {"S1", "S2", "S3"};
  for (int i = 0; i < 3; ++i) {
    core::ParamReader s = springs.child(names[i]);
    g.spring[i].l_max_m = s.get_double("l_max_mm", 1, 1000) * kMm;
    g.spring[i].preload_n = s.get_double("preload_n", 0, 10000);
    g.spring[i].stiffness_n_m = s.get_double("stiffness_n_per_mm", 0.01, 1e5) * 1000.0;
    s.finish();
  }
  springs.finish();
  g.mass_kg = r.get_double("mass_kg", 1, 1000);
  core::ParamReader cog = r.child("cog_mm");
  const double cog_a = cog.get_double("x", -2000, 2000) * kMm;  // SF x (rearward)
  const double cog_b = cog.get_double("z", -2000, 2000) * kMm;  // SF z (up)
  cog.finish();
  g.track_length_m = r.get_double("track_length_mm", 100, 10000) * kMm;
  r.get_double("first_to_last_road_wheel_mm", 1, 5000);
  g.track_width_m = r.get_double("track_width_mm", 1, 1000) * kMm;
  g.track_gauge_m = r.get_double("track_gauge_mm", 1, 5000) * kMm;
  r.get_double("gravity_m_s2", 0, 100);
  core::ParamReader cal = r.child("calibration");
  const double xa = cal.get_double("x_a_mm", -1e4, 1e4) * kMm;
  const double za = cal.get_double("z_a_mm", -1e4, 1e4) * kMm;
  const double th = cal.get_double("theta_deg", -90, 90) * kDeg;
  const double t1 = cal.get_double("theta1_deg", -360, 360) * kDeg;
  const double t2 = cal.get_double("theta2_deg", -360, 360) * kDeg;
  const double t3 = cal.get_double("theta3_deg", -360, 360) * kDeg;
  const double t4 = cal.get_double("theta4_deg", -360, 360) * kDeg;
  g.pretension_n = cal.get_double("pretension_n", 0, 1e5);
  cal.get_double("tolerance_mm", 0, 100);
  cal.finish();
  r.finish();

  // Thesis frame (X rearward, Z up), Appendix B. SF axes: x_sf = (cos th, sin th), z_sf = (-sin th, cos th).
  const V A{xa, za};
  const V xs{std::cos(th), std::sin(th)};
  const V zs{-std::sin(th), std::cos(th)};
  auto sf = [&](double a, double b) { return add(A, add(mul(xs, a), mul(zs, b))); };
  const V D = sf(-(d[1] + d[2]), -(d[3] + d[4]));
  const V E = sf(d[14] + d[15], -(d[3] + d[4]));
  const V F = sf(0.0, -(d[3] + d[4] + d[5]));
  const V B = sf(-d[1], -d[3]);
  const V C = sf(d[14], -d[3]);
  const V S = add(D, mul(V{-std::sin(t4 + a3), std::cos(t4 + a3)}, d[11]));
  const V P = add(S, mul(V{std::sin(t4 + a3 - a4), -std::cos(t4 + a3 - a4)}, d[13]));   // B.1/B.5
  const V O = add(D, mul(V{-std::sin(t4 + a3), std::cos(t4 + a3)}, d[11] + d[12]));     // idler W2
  const V N = add(D, mul(V{-std::sin(t4), std::cos(t4)}, d[10]));                        // B.14/B.15
  const V K = add(F, mul(V{-std::sin(t2 + a1), std::cos(t2 + a1)}, d[6]));              // B.2/B.6
  const V I = add(F, mul(V{std::sin(t1), -std::cos(t1)}, d[6]));                         // B.3/B.7
  const V M = add(E, mul(V{std::sin(t3), -std::cos(t3)}, d[9]));                         // B.4/B.8
  const V L = add(E, mul(V{std::sin(t3 + a2), -std::cos(t3 + a2)}, d[8]));               // B.12/B.13
  // S1 (B.9): J on BFA, H on BRA, d7 from F; horizontal offsets d7 sin(theta2), d7 sin(theta1+alpha1).
  const V J = add(F, mul(V{std::sin(t2), -std::cos(t2)}, d[7]));
  const V H = add(F, mul(V{-std::sin(t1 + a1), std::cos(t1 + a1)}, d[7]));
  // To the hull frame: a = (p-A).x_sf (rearward), b = (p-A).z_sf; hull x = -a, z = b.
  auto hull = [&](V p) {
    const V q{p.x - A.x, p.z - A.z};
    return Point2{-(q.x * xs.x + q.z * xs.z), q.x * zs.x + q.z * zs.z};
  };
  g.wheel[0] = Point2{0.0, 0.0};
  g.wheel[1] = hull(O);
  g.wheel[2] = hull(P);
  g.wheel[3] = hull(K);
  g.wheel[4] = hull(I);
  g.wheel[5] = hull(M);
  g.hinge_d = hull(D);
  g.hinge_f = hull(F);
  g.hinge_e = hull(E);
  g.b = hull(B);
  g.n = hull(N);
  g.j = hull(J);
  g.h = hull(H);
  g.c = hull(C);
  g.l = hull(L);
  g.cog = Point2{-cog_a, cog_b};
  g.alpha1_rad = a1;
  g.calibration_joint_rad[0] = t1;
  g.calibration_joint_rad[1] = t2;
  g.calibration_joint_rad[2] = t3;
  g.calibration_joint_rad[3] = t4;
  g.calibration_x_a_m = xa;
  g.calibration_pitch_rad = th;
  g.calibration_z_a_m = za;
  return g;
}

}  // namespace polibot::sim
