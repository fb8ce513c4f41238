#include "polibot/odometry/kinematics.hpp"

#include <cmath>

namespace polibot::odometry {

double track_displacement_m(const TrackGeometry& g, int32_t count_now, int32_t count_before) {
  // Unsigned subtraction then a signed view: the int32 counter may wrap.
  const int32_t d =
      static_cast<int32_t>(static_cast<uint32_t>(count_now) - static_cast<uint32_t>(count_before));
  const double motor_rev = static_cast<double>(d) / g.encoder_counts_per_rev;
  return motor_rev / g.gear_ratio * 2.0 * M_PI * g.sprocket_radius_m;
}

BodyRates body_rates(const TrackGeometry& g, double u_l, double u_r, double slip_l, double slip_r) {
  const double v_xl = u_l * (1.0 - slip_l);  // Eq. 3.71
  const double v_xr = u_r * (1.0 - slip_r);  // Eq. 3.70
  return {0.5 * (v_xr + v_xl), (v_xr - v_xl) / g.track_gauge_m};
}

void integrate_planar(PlanarPose& p, double ds_m, double dyaw_rad) {
  const double mid = p.yaw_rad + 0.5 * dyaw_rad;
  p.x_m += ds_m * std::cos(mid);
  p.y_m += ds_m * std::sin(mid);
  p.yaw_rad = wrap_angle(p.yaw_rad + dyaw_rad);
}

double wrap_angle(double a) {
  if (!std::isfinite(a)) return 0.0;
  a = std::remainder(a, 2.0 * M_PI);
  return a <= -M_PI ? a + 2.0 * M_PI : a;
}

}  // namespace polibot::odometry
