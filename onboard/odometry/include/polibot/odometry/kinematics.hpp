#pragma once
// Skid-steer tracked-vehicle kinematics of thesis section 3.3.4 (Eqs. 3.65-3.71) and the two
// dead-reckoning baselines the filter is compared with. Pure functions and small value types: no
// allocation, no I/O, no clock.
//
//   v_xl = R w_l / tau (1 - S_l)      (3.71)     v_x = (v_xr + v_xl) / 2   (3.68)
//   v_xr = R w_r / tau (1 - S_r)      (3.70)     r   = (v_xr - v_xl) / B   (3.69)
//   X' = v_x cos(theta) - v_y sin(theta), Y' = v_x sin(theta) + v_y cos(theta), theta' = r
// R sprocket radius, w motor speed, tau gearbox ratio, S track slip, B track gauge.
// Here w / tau is measured directly as the sprocket angle increment from the motor encoders.
#include <cstdint>

namespace polibot::odometry {

struct TrackGeometry {
  double sprocket_radius_m = 0.1;        // R, W1 radius (section 3.2.1)
  double gear_ratio = 30.0;              // tau, motor / sprocket speed
  double encoder_counts_per_rev = 4096;  // quadrature counts per MOTOR revolution
  double track_gauge_m = 0.615;          // B, distance between the track centre lines
};

// Track (belt) surface displacement, m, for a motor-encoder count increment. The increment is
// the wrap-around difference of two int32 counts, so a counter wrap is not a jump.
double track_displacement_m(const TrackGeometry& g, int32_t count_now, int32_t count_before);

// Body speed and yaw rate of Eqs. 3.68-3.71 for track surface speeds u_l, u_r (= R w / tau, m/s)
// and slips S_l, S_r.
struct BodyRates {
  double v_x_m_s;  // v_x, Eq. 3.68
  double r_rad_s;  // r, Eq. 3.69
};
BodyRates body_rates(const TrackGeometry& g, double u_l, double u_r, double slip_l, double slip_r);

// Planar dead reckoning (Eqs. 3.65-3.67 with v_y = 0), integrated per step with the midpoint
// heading. Two baselines use it: plain encoder odometry (heading from Eq. 3.69 with S = 0) and
// encoder + gyro heading (r from the bias-corrected gyro).
struct PlanarPose {
  double x_m = 0, y_m = 0, yaw_rad = 0;
};
// Advances pose by a forward displacement ds (m) and a heading change dyaw (rad).
void integrate_planar(PlanarPose& pose, double ds_m, double dyaw_rad);

// Wraps an angle to (-pi, pi].
double wrap_angle(double a);

}  // namespace polibot::odometry
