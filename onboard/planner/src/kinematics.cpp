#include "polibot/planner/kinematics.hpp"

#include <algorithm>
#include <cmath>

namespace polibot::planner {

TrackSpeeds track_speeds(const TrackKinematics& k, double v, double omega) {
  TrackSpeeds t;
  if (!std::isfinite(v) || !std::isfinite(omega)) v = omega = 0;  // never command NaN
  // Eqs. 3.68-3.69 inverted: v_xr = v + r B / 2, v_xl = v - r B / 2.
  const double vr = v + omega * k.track_gauge_m * 0.5;
  const double vl = v - omega * k.track_gauge_m * 0.5;
  // Eqs. 3.70-3.71: v_x = R ω / τ (1 - S) -> sprocket speed ω/τ = v_x / (R (1 - S)).
  double sl = vl / (k.sprocket_radius_m * (1.0 - k.slip_left));
  double sr = vr / (k.sprocket_radius_m * (1.0 - k.slip_right));
  const double peak = std::max(std::fabs(sl), std::fabs(sr));
  if (peak > k.max_sprocket_rad_s && peak > 0) {
    const double s = k.max_sprocket_rad_s / peak;
    sl *= s;
    sr *= s;
    t.limited = true;
  }
  t.sprocket_rad_s[0] = sl;
  t.sprocket_rad_s[1] = sr;
  t.motor_rad_s[0] = sl * k.gearbox_ratio;
  t.motor_rad_s[1] = sr * k.gearbox_ratio;
  body_speeds(k, sl, sr, &t.v_m_s, &t.omega_rad_s);
  return t;
}

void body_speeds(const TrackKinematics& k, double sl, double sr, double* v, double* omega) {
  const double vxl = k.sprocket_radius_m * sl * (1.0 - k.slip_left);   // Eq. 3.71
  const double vxr = k.sprocket_radius_m * sr * (1.0 - k.slip_right);  // Eq. 3.70
  *v = 0.5 * (vxr + vxl);                                              // Eq. 3.68
  *omega = (vxr - vxl) / k.track_gauge_m;                              // Eq. 3.69
}

void integrate_pose(double v, double omega, double dt, double* x, double* y, double* th) {
  // Eqs. 3.65-3.67 with v_y = 0.
  *x += v * std::cos(*th) * dt;
  *y += v * std::sin(*th) * dt;
  *th += omega * dt;
}

double realign_length_m(const std::array<double, 2>* pts, size_t n, double x, double y, double yaw,
                        const PursuitTurn& p) {
  if (n < 2 || !(p.max_yaw_rate_rad_s > 0)) return 0.0;
  size_t i = 0;
  double acc = 0;
  while (i + 1 < n && acc < p.lookahead_m) {
    acc += std::hypot(pts[i + 1][0] - pts[i][0], pts[i + 1][1] - pts[i][1]);
    ++i;
  }
  const double e =
      std::fabs(std::remainder(std::atan2(pts[i][1] - y, pts[i][0] - x) - yaw, 2 * M_PI));
  return p.max_speed_m_s * std::max(0.0, e - p.turn_in_place_rad) / p.max_yaw_rate_rad_s;
}

}  // namespace polibot::planner
