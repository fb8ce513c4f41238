#include "polibot/sim/vehicle_geometry.hpp"

#include <cmath>

#include "polibot/suspension/geometry.hpp"

namespace polibot::sim {

// The one place the simulator reads the linkage: the suspension library's loader and its
// side-frame points at the file's calibration configuration (one source of truth).
VehicleGeometry load_vehicle_geometry(const std::string& path) {
  const suspension::PolibotGeometry pg = suspension::load_geometry(path);
  const suspension::SuspensionConfig& q = pg.calibration_config;
  const suspension::SideFramePoints sp = suspension::side_frame_points(pg, q);
  VehicleGeometry g;
  // Side frame (x forward, z up, origin under W3) -> hull frame (origin A, axes pitched by theta,
  // nose down positive): hull x = (cos th, -sin th), hull z = (sin th, cos th) in the side frame.
  const double th = sp.pitch_rad;
  const suspension::Vec2 A = sp.sprocket_a;
  auto hull = [&](const suspension::Vec2& p) {
    const double dx = p.x - A.x, dz = p.z - A.z;
    return Point2{dx * std::cos(th) - dz * std::sin(th), dx * std::sin(th) + dz * std::cos(th)};
  };
  for (int i = 0; i < 6; ++i) {
    g.wheel[i] = hull(sp.wheel_center[i]);
    g.radius_m[i] = sp.wheel_radius_m[i];
  }
  g.wheel[0] = Point2{0.0, 0.0};
  g.hinge_d = hull(sp.hinge_d);
  g.hinge_e = hull(sp.hinge_e);
  g.hinge_f = hull(sp.hinge_f);
  g.j = hull(sp.spring_end[0][0]);
  g.h = hull(sp.spring_end[0][1]);
  g.c = hull(sp.spring_end[1][0]);
  g.l = hull(sp.spring_end[1][1]);
  g.b = hull(sp.spring_end[2][0]);
  g.n = hull(sp.spring_end[2][1]);
  g.cog = hull(sp.cog);
  for (int i = 0; i < 3; ++i) {
    g.spring[i].l_max_m = pg.spring[i].l_max_m;
    g.spring[i].preload_n = pg.spring[i].preload_n;
    g.spring[i].stiffness_n_m = pg.spring[i].stiffness_n_per_m;
  }
  g.alpha1_rad = pg.alpha_rad[1];
  for (int i = 0; i < 4; ++i) g.calibration_joint_rad[i] = q.joint_rad[i];
  g.calibration_x_a_m = q.x_a_m;
  g.calibration_pitch_rad = q.theta_rad;
  g.calibration_z_a_m = q.z_a_m;
  g.mass_kg = pg.mass_kg;
  g.track_length_m = pg.track_length_m;
  g.track_width_m = pg.track_width_m;
  g.track_gauge_m = pg.track_gauge_m;
  g.pretension_n = pg.calibration_pretension_n;
  return g;
}

}  // namespace polibot::sim
