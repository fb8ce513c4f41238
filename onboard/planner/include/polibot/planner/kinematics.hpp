#pragma once
// Skid-steer kinematics of a tracked vehicle (thesis Eqs. 3.65-3.71), library polibot_planner.
#include <array>
#include <cstddef>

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

// The pursuit rule of the planner node (drive.*): it aims at the point lookahead_m along the path
// and, when the heading error e exceeds turn_in_place_rad, turns on the spot at max_yaw_rate.
struct PursuitTurn {
  double lookahead_m = 1.0;
  double turn_in_place_rad = 0.785398;
  double max_yaw_rate_rad_s = 0.6;
  double max_speed_m_s = 0.4;
};
// Length a path costs the rover at (x, y, yaw) before it drives along it: the time pursuit turns
// on the spot onto it, (|e| - turn_in_place) / max_yaw_rate, as metres at max_speed (0 when
// |e| <= turn_in_place, fewer than 2 points or no yaw rate). e is measured to the aim point,
// lookahead_m along pts from pts[0]. The curve below turn_in_place, driven at v cos e, is not
// counted (a lower bound).
double realign_length_m(const std::array<double, 2>* pts, size_t n, double x, double y, double yaw,
                        const PursuitTurn& p);

}  // namespace polibot::planner
