#pragma once
// Skid-steer kinematics of a tracked vehicle (thesis Eqs. 3.65-3.71), library polibot_planner.
namespace polibot::planner {

struct TrackKinematics {
  double sprocket_radius_m = 0.1;   // R
  double track_gauge_m = 0.6;       // B
  double gearbox_ratio = 30;        // τ
  double slip_left = 0.0;           // S_l, 0..<1
  double slip_right = 0.0;          // S_r
  double max_sprocket_rad_s = 5.0;  // limit of either sprocket, rad/s
};

struct TrackSpeeds {
  double sprocket_rad_s[2] = {0, 0};  // left, right sprocket speeds (= motor speed / τ), rad/s
  double motor_rad_s[2] = {0, 0};     // ω_l, ω_r motor shaft, rad/s
  double v_m_s = 0;                   // achieved v_x after limiting
  double omega_rad_s = 0;             // achieved r after limiting
  bool limited = false;               // true when scaled down to the sprocket limit
};

// Inverse of Eqs. 3.68-3.71: v_x, r -> v_xl, v_xr -> ω = τ v / (R (1 - S)). When a sprocket would
// exceed its limit both are scaled by the same factor, which keeps the curvature v/r (Eq. 3.64).
TrackSpeeds track_speeds(const TrackKinematics& k, double v_m_s, double omega_rad_s);
// Forward Eqs. 3.68-3.71 from sprocket speeds.
void body_speeds(const TrackKinematics& k, double sprocket_left, double sprocket_right,
                 double* v_m_s, double* omega_rad_s);
// One Euler step of Eqs. 3.65-3.67 with sideslip β = 0 (v_y = 0): pose (x, y, θ) advanced by dt.
void integrate_pose(double v_m_s, double omega_rad_s, double dt_s, double* x, double* y,
                    double* th);

}  // namespace polibot::planner
