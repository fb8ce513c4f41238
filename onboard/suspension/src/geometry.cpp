#include "polibot/suspension/geometry.hpp"

#include "polibot/core/world.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace polibot::suspension {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

inline Vec2 add(const Vec2& a, const Vec2& b, double s = 1.0) {
  return {a.x + s * b.x, a.z + s * b.z};
}
// Body vector (bx, bz) of the SF rotated by theta (the form of every SF term in B.1-B.8).
inline Vec2 rot(double c, double s, double bx, double bz) {
  return {bx * c - bz * s, bx * s + bz * c};
}
// Direction at absolute angle phi measured from +Z towards -X: (-sin, cos), as d11 in B.1/B.5.
inline Vec2 up_dir(double phi) { return {-std::sin(phi), std::cos(phi)}; }
// Direction at absolute angle phi measured from -Z towards +X: (sin, -cos), as d9 in B.4/B.8.
inline Vec2 down_dir(double phi) { return {std::sin(phi), -std::cos(phi)}; }
inline double dist(const Vec2& a, const Vec2& b) { return std::hypot(b.x - a.x, b.z - a.z); }

// Angle wrapped into [lo, lo + 2*pi).
inline double wrap_from(double a, double lo) {
  double w = std::fmod(a - lo, 2.0 * kPi);
  if (w < 0.0) w += 2.0 * kPi;
  return w + lo;
}

}  // namespace

ThesisPoints thesis_frame_points(const PolibotGeometry& g, const SuspensionConfig& q) {
  const auto& d = g.d_m;
  const auto& al = g.alpha_rad;
  const double c = std::cos(q.theta_rad), s = std::sin(q.theta_rad);
  const double t1 = q.joint_rad[0], t2 = q.joint_rad[1], t3 = q.joint_rad[2], t4 = q.joint_rad[3];
  ThesisPoints out;
  auto& p = out.p;
  const Vec2 a{q.x_a_m, q.z_a_m};
  p[kPointA] = a;
  p[kPointB] = add(a, rot(c, s, -d[1], -d[3]));
  p[kPointC] = add(a, rot(c, s, d[14], -d[3]));
  p[kPointD] = add(a, rot(c, s, -(d[1] + d[2]), -(d[3] + d[4])));  // B.1/B.5
  p[kPointE] = add(a, rot(c, s, d[14] + d[15], -(d[3] + d[4])));   // B.4/B.8
  p[kPointF] = add(a, rot(c, s, 0.0, -(d[3] + d[4] + d[5])));      // B.2/B.3
  p[kPointG] = add(a, rot(c, s, g.cog_x_m, g.cog_z_m));
  // FSA (D N O S P): N at d10 along theta4 (B.14/B.15), S at d11 along theta4+alpha3 (B.1),
  // P at d13 from S along theta4+alpha3-alpha4 (B.1/B.5); the idler O continues D->S by d12.
  p[kPointN] = add(p[kPointD], up_dir(t4), d[10]);
  p[kPointS] = add(p[kPointD], up_dir(t4 + al[3]), d[11]);
  p[kPointO] = add(p[kPointD], up_dir(t4 + al[3]), d[11] + d[12]);
  p[kPointP] = add(p[kPointS], down_dir(t4 + al[3] - al[4]), d[13]);
  // Bogie: BFA (J F K), BRA (H F I) (B.2/B.3/B.6/B.7/B.9).
  p[kPointK] = add(p[kPointF], up_dir(t2 + al[1]), d[6]);
  p[kPointJ] = add(p[kPointF], up_dir(t2), d[7]);
  p[kPointI] = add(p[kPointF], down_dir(t1), d[6]);
  p[kPointH] = add(p[kPointF], down_dir(t1 + al[1]), d[7]);
  // RSA (E L M) (B.4/B.8/B.12/B.13).
  p[kPointM] = add(p[kPointE], down_dir(t3), d[9]);
  p[kPointL] = add(p[kPointE], down_dir(t3 + al[2]), d[8]);
  return out;
}

std::array<double, 3> spring_lengths(const ThesisPoints& pts) {
  // B.9 is the horizontal projection d7*(sin theta2 + sin(theta1+alpha1)); we use the true
  // distance (identical when the bogie is symmetric, as at the baseline).
  return {dist(pts[kPointH], pts[kPointJ]), dist(pts[kPointC], pts[kPointL]),
          dist(pts[kPointB], pts[kPointN])};
}

TrackGeometry compute_track(const PolibotGeometry& g, const ThesisPoints& pts) {
  const std::array<Vec2, 6> cen = {pts[kPointA], pts[kPointO], pts[kPointP],
                                   pts[kPointK], pts[kPointI], pts[kPointM]};
  std::array<double, 6> r;
  for (int i = 0; i < 6; ++i) r[i] = g.wheel_radius_m[i + 1];
  return compute_track_loop(cen, r);
}

TrackGeometry compute_track_loop(const std::array<Vec2, 6>& cen, const std::array<double, 6>& r) {
  TrackGeometry t;
  // Decide how the track meets each wheel.
  std::array<Vec2, 6> c = cen;  // effective centre (kink: the pressing point)
  std::array<double, 6> rho{};  // signed radius: +r inside, -r outside (B.27/B.28), 0 kink
  for (int i = 0; i < 6; ++i) {
    const int ip = (i + 5) % 6, in = (i + 1) % 6;
    t.wrap[i] = WheelWrap::kInside;
    rho[i] = r[i];
    if (i == 3 || i == 4) {
      // Road wheels W4/W5: inside when the wheel pokes through the tangent line of its
      // neighbours (exterior side), else the track is pressed against it at one point.
      const double dx = cen[in].x - cen[ip].x, dz = cen[in].z - cen[ip].z;
      const double dd = std::hypot(dx, dz);
      const double cg = (r[ip] - r[in]) / dd;
      if (dd <= 0.0 || std::fabs(cg) >= 1.0) return t;
      const double nu = std::atan2(dz, dx) - std::acos(cg);
      const Vec2 n{std::cos(nu), std::sin(nu)};
      const double line = n.x * cen[ip].x + n.z * cen[ip].z + r[ip];
      const double poke = n.x * cen[i].x + n.z * cen[i].z + r[i] - line;
      if (poke < 0.0) {
        t.wrap[i] = WheelWrap::kKink;
        rho[i] = 0.0;
        c[i] = add(cen[i], n, r[i]);
      }
    } else if (i == 0 || i == 1) {
      // Sprocket/idler: outside the loop when the centre polygon turns clockwise there.
      const double cross = (cen[i].x - cen[ip].x) * (cen[in].z - cen[i].z) -
                           (cen[i].z - cen[ip].z) * (cen[in].x - cen[i].x);
      if (cross < 0.0) {
        t.wrap[i] = WheelWrap::kOutside;
        rho[i] = -r[i];
      }
    }
  }
  std::array<double, 6> nu{};  // exterior-normal angle of each segment (delta - gamma, B.19/B.21)
  double length = 0.0;
  for (int k = 0; k < 6; ++k) {
    const int a = k, b = (k + 1) % 6;
    const double dx = c[b].x - c[a].x, dz = c[b].z - c[a].z;
    const double dd = std::hypot(dx, dz);
    const double dr = rho[a] - rho[b];
    if (!(dd > std::fabs(dr))) return t;  // overlapping wheels (or NaN): no tangent
    nu[k] = std::atan2(dz, dx) - std::acos(dr / dd);
    const Vec2 n{std::cos(nu[k]), std::sin(nu[k])};
    t.seg_start[k] = add(c[a], n, rho[a]);
    t.seg_end[k] = add(c[b], n, rho[b]);
    t.seg_length_m[k] = std::sqrt(dd * dd - dr * dr);  // B.23
    length += t.seg_length_m[k];
  }
  for (int i = 0; i < 6; ++i) {
    const double in_nu = nu[(i + 5) % 6], out_nu = nu[i];
    double arc = 0.0;
    if (t.wrap[i] == WheelWrap::kInside) {
      // B.18 with the 2*pi wrap of the B.24 footnote; road wheels wrap from -pi/2 so that a
      // straight track (zero turn, rounding either way) gives zero and not 2*pi.
      const double lo = (i >= 2) ? -0.5 * kPi : 0.0;
      arc = std::max(0.0, wrap_from(out_nu - in_nu, lo));
    } else if (t.wrap[i] == WheelWrap::kOutside) {
      arc = wrap_from(in_nu - out_nu, 0.0);  // track turns clockwise around an outside wheel
    }
    t.arc_m[i] = r[i] * arc;
    length += t.arc_m[i];
  }
  t.length_m = length;
  t.valid = std::isfinite(length);
  return t;
}

SideFramePoints side_frame_points(const PolibotGeometry& g, const SuspensionConfig& q) {
  const ThesisPoints p = thesis_frame_points(g, q);
  auto side = [&](int id) { return Vec2{-p[id].x, p[id].z}; };
  SideFramePoints s;
  s.sprocket_a = side(kPointA);
  s.hinge_d = side(kPointD);
  s.hinge_e = side(kPointE);
  s.hinge_f = side(kPointF);
  s.fsa_elbow_s = side(kPointS);
  s.cog = side(kPointG);
  s.wheel_center = {side(kPointA), side(kPointO), side(kPointP),
                    side(kPointK), side(kPointI), side(kPointM)};
  for (int i = 0; i < 6; ++i) s.wheel_radius_m[i] = g.wheel_radius_m[i + 1];
  s.spring_end = {{{side(kPointJ), side(kPointH)},
                   {side(kPointC), side(kPointL)},
                   {side(kPointB), side(kPointN)}}};
  s.pitch_rad = q.theta_rad;
  return s;
}

std::string default_geometry_path() { return core::load_world(core::default_world_path()).geometry_file; }

PolibotGeometry parse_geometry(core::ParamReader& r) {
  PolibotGeometry g;
  {
    core::ParamReader d = r.child("dimensions_mm");
    for (int i = 1; i <= 15; ++i) {
      const std::string key = "d" + std::to_string(i);
      // d14/d15 are signed X offsets along the SF (negative = forward of A); the rest are lengths.
      const double lo = (i == 14 || i == 15) ? -1000.0 : (i == 12 ? 0.0 : 1e-3);
      g.d_m[i] = 1e-3 * d.get_double(key, lo, 1000.0);
    }
    d.finish();
  }
  {
    core::ParamReader a = r.child("angles_deg");
    for (int i = 1; i <= 4; ++i)
      g.alpha_rad[i] = kDeg * a.get_double("alpha" + std::to_string(i), -360.0, 360.0);
    a.finish();
  }
  {
    core::ParamReader w = r.child("wheel_radius_mm");
    for (int i = 1; i <= 6; ++i)
      g.wheel_radius_m[i] = 1e-3 * w.get_double("r" + std::to_string(i), 1.0, 500.0);
    w.finish();
  }
  {
    core::ParamReader sp = r.child("springs");
    for (int i = 0; i < 3; ++i) {
      core::ParamReader s = sp.child("S" + std::to_string(i + 1));
      g.spring[i].l_max_m = 1e-3 * s.get_double("l_max_mm", 1.0, 1000.0);
      g.spring[i].preload_n = s.get_double("preload_n", 0.0, 1e5);
      g.spring[i].stiffness_n_per_m = 1e3 * s.get_double("stiffness_n_per_mm", 1e-3, 1e5);
      s.finish();
    }
    sp.finish();
  }
  g.mass_kg = r.get_double("mass_kg", 1.0, 10000.0);
  {
    core::ParamReader cg = r.child("cog_mm");
    g.cog_x_m = 1e-3 * cg.get_double("x", -2000.0, 2000.0);
    g.cog_z_m = 1e-3 * cg.get_double("z", -2000.0, 2000.0);
    cg.finish();
  }
  g.track_length_m = 1e-3 * r.get_double("track_length_mm", 100.0, 20000.0);
  g.first_to_last_road_wheel_m = 1e-3 * r.get_double("first_to_last_road_wheel_mm", 10.0, 5000.0);
  g.track_width_m = 1e-3 * r.get_double("track_width_mm", 1.0, 2000.0);
  g.track_gauge_m = 1e-3 * r.get_double("track_gauge_mm", 10.0, 10000.0);
  g.gravity_m_s2 = r.get_double("gravity_m_s2", 0.1, 100.0);
  {
    core::ParamReader c = r.child("calibration");
    g.calibration_config.x_a_m = 1e-3 * c.get_double("x_a_mm", -5000.0, 5000.0);
    g.calibration_config.z_a_m = 1e-3 * c.get_double("z_a_mm", -5000.0, 5000.0);
    g.calibration_config.theta_rad = kDeg * c.get_double("theta_deg", -180.0, 180.0);
    for (int i = 0; i < 4; ++i)
      g.calibration_config.joint_rad[i] =
          kDeg * c.get_double("theta" + std::to_string(i + 1) + "_deg", -360.0, 360.0);
    g.calibration_pretension_n = c.get_double("pretension_n", 0.0, 1e5);
    g.calibration_tolerance_m = 1e-3 * c.get_double("tolerance_mm", 1e-3, 50.0);
    c.finish();
  }
  r.finish();
  check_geometry_consistency(g, r.source());
  return g;
}

PolibotGeometry load_geometry(const std::string& path) {
  core::ParamReader r = core::ParamReader::from_file(path);
  return parse_geometry(r);
}

void check_geometry_consistency(const PolibotGeometry& g, const std::string& source) {
  const ThesisPoints p = thesis_frame_points(g, g.calibration_config);
  const double tol = g.calibration_tolerance_m;
  auto fail = [&](const std::string& key, const std::string& what, double got, double want) {
    std::ostringstream s;
    s << source << ": parameter '" << key << "': inconsistent geometry: " << what << " is "
      << got * 1e3 << " mm at the calibration configuration, expected " << want * 1e3
      << " mm (tolerance " << tol * 1e3 << " mm)";
    throw core::ParamError(s.str());
  };
  auto check = [&](const std::string& key, const std::string& what, double got, double want) {
    if (!(std::fabs(got - want) <= tol)) fail(key, what, got, want);
  };
  // Flat ground Z = 0, X_CP3 = 0 (Table 4.6): the loop closures B.1-B.8 must put every road
  // wheel on the ground and W6 at the stated distance from W3.
  check("dimensions_mm.d13", "X of W3 centre (B.1)", p[kPointP].x, 0.0);
  check("dimensions_mm.d13", "height of W3 centre (B.5)", p[kPointP].z, g.wheel_radius_m[3]);
  check("dimensions_mm.d6", "height of W4 centre (B.6)", p[kPointK].z, g.wheel_radius_m[4]);
  check("dimensions_mm.d6", "height of W5 centre (B.7)", p[kPointI].z, g.wheel_radius_m[5]);
  check("dimensions_mm.d9", "height of W6 centre (B.8)", p[kPointM].z, g.wheel_radius_m[6]);
  check("first_to_last_road_wheel_mm", "W3-W6 distance (B.1, B.4)", p[kPointM].x - p[kPointP].x,
        g.first_to_last_road_wheel_m);
  const TrackGeometry t = compute_track(g, p);
  if (!t.valid) fail("dimensions_mm.d12", "track path (wheels overlap)", 0.0, g.track_length_m);
  check("track_length_mm", "track length (B.24)", t.length_m, g.track_length_m);
  const auto len = spring_lengths(p);
  const char* keys[3] = {"dimensions_mm.d7", "dimensions_mm.d8", "dimensions_mm.d10"};
  const char* names[3] = {"S1 length (B.9)", "S2 length (B.10)", "S3 length (B.11)"};
  for (int i = 0; i < 3; ++i) {
    if (len[i] > g.spring[i].l_max_m + tol || len[i] < 0.3 * g.spring[i].l_max_m)
      fail(keys[i], names[i], len[i], g.spring[i].l_max_m);
  }
  // Bodies must not interpenetrate: neighbouring road wheels must not overlap.
  const int wheels[4] = {kPointP, kPointK, kPointI, kPointM};
  for (int i = 0; i < 3; ++i) {
    const double gap =
        dist(p[wheels[i]], p[wheels[i + 1]]) - g.wheel_radius_m[3 + i] - g.wheel_radius_m[4 + i];
    if (gap < 0.0)
      fail(i == 1 ? "dimensions_mm.d6" : "dimensions_mm.d9", "gap between road wheels", gap, 0.0);
  }
}

}  // namespace polibot::suspension
