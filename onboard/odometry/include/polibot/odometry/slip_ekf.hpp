#pragma once
// Slip-aware extended Kalman filter for a skid-steer tracked rover, on fixed-size Eigen types (no
// heap allocation after construction, every call is O(1)).
//
// State (13): planar pose X, Y, yaw theta (map frame, Eqs. 3.65-3.67), attitude roll, pitch,
// body forward speed v_x and acceleration a_x, track slips S_l, S_r (Eqs. 3.70-3.71), gyro biases
// (x, y, z) and the accelerometer x bias. Map frame: x east, y north, z up; body frame: x forward,
// y left, z up; Euler angles Z-Y-X (yaw, pitch, roll), body to map.
//
// Inputs and measurements:
//  - predict(): the bias-corrected gyro drives the attitude (Euler-rate kinematics), v_x the
//    position (X' = v_x cos(pitch) cos(theta), Y' = v_x cos(pitch) sin(theta); lateral body speed
//    is process noise proportional to |v_x|: the ICR offset / sideslip angle beta of Eq. 3.62 is
//    not estimated), a_x is a first-order Gauss-Markov process.
//  - update_tracks(): both tracks' surface speeds u = R w / tau (encoders) with the rigid-body
//    relation v_x -/+ r B / 2 = u (1 - S), an implicit measurement (residual 0 - h), r = gyro z.
//  - update_accel(): specific force = gravity in the body frame + (a_x, r v_x, 0) corrects roll,
//    pitch and a_x when the tracks run at a steady speed and | |f| - g | is small; otherwise only
//    the forward axis corrects a_x (4x the variance), counted as "skipped" (dynamic).
//  - update_zero_velocity(): tracks at rest -> v_x = a_x = 0 and gyro = bias (bias calibration).
//  - update_fix(): an absolute position (and optionally yaw) fix with its covariance, fused only
//    when its Mahalanobis distance passes the chi-square gate (else counted as an outlier).
// Every call validates its inputs (non-finite / out-of-range -> BadInput, state untouched) and
// checks the result (non-finite state or non-positive variance -> the pre-call state is restored,
// Numerical). The filter never holds a NaN.
#include <Eigen/Dense>
#include <cstdint>

#include "polibot/odometry/kinematics.hpp"

namespace polibot::odometry {

enum StateIndex : int {
  kX = 0,
  kY,
  kYaw,
  kRoll,
  kPitch,
  kV,
  kA,
  kSlipL,
  kSlipR,
  kBgx,
  kBgy,
  kBgz,
  kBax,
  kStateSize
};
using StateVector = Eigen::Matrix<double, kStateSize, 1>;
using StateMatrix = Eigen::Matrix<double, kStateSize, kStateSize>;

struct FilterConfig {
  TrackGeometry geometry;
  double gravity_m_s2 = 9.81;
  // Process noise (continuous densities).
  double gyro_noise_density = 2e-4;      // rad/s/sqrt(Hz)
  double gyro_bias_walk = 1e-6;          // rad/s/sqrt(s)
  double accel_bias_walk = 1e-4;         // m/s^2/sqrt(s)
  double jerk_density = 0.5;             // m/s^3/sqrt(Hz), drives a_x
  double accel_time_constant_s = 0.5;    // Gauss-Markov time constant of a_x
  double speed_density = 0.01;           // m/s/sqrt(Hz), unmodelled v_x changes
  double slip_walk = 0.05;               // 1/sqrt(s), random walk of each track slip
  double slip_min_speed_m_s = 0.05;      // slips are held below this track speed
  double slip_time_constant_s = 0.0;     // > 0: slips revert to 0 with this time constant
  double lateral_fraction = 0.02;        // sideslip: position noise = this x |v_x| (1/sqrt(Hz))
  double position_floor_density = 1e-4;  // m/sqrt(Hz)
  // Measurement noise.
  double track_speed_noise_m_s = 0.005;    // encoder-derived track speed, per sample
  double kinematic_noise_m_s = 0.01;       // unmodelled track/ground kinematics, per sample
  // Soft prior on the common mode of the slips, h_l S_l + h_r S_r = 0 (m/s): the slip speed the
  // two tracks share is barely observable from encoders + IMU, so without it the minimum-norm
  // split of the turning slip (gyro vs track difference) sets the forward speed. <= 0: off.
  // Applied only while turning, |bias-corrected gyro z| >= common_slip_min_yaw_rate_rad_s: driving
  // straight the two slips are split evenly anyway, and a real common slip (soft ground, a track
  // slipping more than the other) must not be hidden.
  double common_slip_noise_m_s = 0.01;
  double common_slip_min_yaw_rate_rad_s = 0.05;
  double gyro_noise_rad_s = 0.002;         // per sample (for r in the track update, ZUPT)
  double accel_noise_m_s2 = 0.3;           // per sample, incl. vibration
  double hard_accel_threshold_m_s2 = 0.5;  // | |f| - g | above this: no attitude update
  double zupt_speed_noise_m_s = 0.002;
  // Gates (chi-square thresholds on the normalised innovation squared).
  double gate_tracks = 30.0;               // 2 dof
  double gate_accel = 40.0;                // 3 dof
  double gate_fix2 = 13.8;                 // 2 dof, p = 0.999
  double gate_fix3 = 16.3;                 // 3 dof, p = 0.999
  double slip_min = -1.0, slip_max = 1.0;  // projection of S_l, S_r after updates
  double max_abs_pitch_rad = 1.2;          // beyond this the Euler kinematics are singular
};

struct InitialState {
  double x_m = 0, y_m = 0, yaw_rad = 0, roll_rad = 0, pitch_rad = 0;
  double gyro_bias_rad_s[3] = {0, 0, 0};
  double accel_bias_x_m_s2 = 0;
  // 1-sigma
  double position_std_m = 0.05, yaw_std_rad = 0.01, attitude_std_rad = 0.01;
  double gyro_bias_std_rad_s = 0.003, accel_bias_std_m_s2 = 0.05, slip_std = 0.1;
};

struct PoseFix {
  double x_m = 0, y_m = 0, yaw_rad = 0;
  bool has_yaw = false;
  double covariance[3][3] = {};  // x, y, yaw (row-major); the yaw row/column is used if has_yaw
};

enum class UpdateResult : uint8_t { Fused, Gated, Skipped, BadInput, Numerical };

// Per-measurement-kind innovation statistics (normalised innovation squared).
struct InnovationStats {
  double last_nis = 0;
  double sum_nis = 0;
  int64_t fused = 0, gated = 0, skipped = 0, bad_input = 0, numerical = 0;
  void count(UpdateResult r, double nis);
  double mean_nis() const { return fused > 0 ? sum_nis / static_cast<double>(fused) : 0.0; }
};

class SlipEkf {
 public:
  explicit SlipEkf(const FilterConfig& config);
  void initialize(const InitialState& init);
  bool initialized() const { return initialized_; }

  // Propagates by dt_s (0 < dt <= 1 s) with the body gyro rates (rad/s).
  UpdateResult predict(double dt_s, const double gyro_rad_s[3]);
  // u_l, u_r: track surface speeds R w / tau, m/s; gyro_z: body z rate, rad/s. h_l, h_r: the
  // speeds the slip Jacobian uses, a low-passed u: with the raw (noisy) u in the Jacobian the gain
  // and the innovation share the noise, an errors-in-variables bias that drives S towards 1.
  UpdateResult update_tracks(double u_l, double u_r, double gyro_z_rad_s, double h_l, double h_r);
  UpdateResult update_tracks(double u_l, double u_r, double gyro_z_rad_s) {
    return update_tracks(u_l, u_r, gyro_z_rad_s, u_l, u_r);
  }
  // f: body specific force (m/s^2); gyro_z: body z rate (rad/s); tracks_steady: the track speeds
  // are not changing (the caller's test), so f is a tilt reference.
  UpdateResult update_accel(const double f_m_s2[3], double gyro_z_rad_s, bool tracks_steady);
  UpdateResult update_zero_velocity(const double gyro_rad_s[3]);
  UpdateResult update_fix(const PoseFix& fix);

  const StateVector& state() const { return x_; }
  const StateMatrix& covariance() const { return P_; }
  const FilterConfig& config() const { return config_; }
  const InnovationStats& tracks_stats() const { return tracks_; }
  const InnovationStats& accel_stats() const { return accel_; }
  const InnovationStats& zupt_stats() const { return zupt_; }
  const InnovationStats& fix_stats() const { return fix_; }
  int64_t predict_bad_input() const { return predict_bad_; }
  int64_t predict_numerical() const { return predict_numerical_; }

 private:
  template <int M>
  UpdateResult fuse(const Eigen::Matrix<double, M, 1>& innovation,
                    const Eigen::Matrix<double, M, kStateSize>& H,
                    const Eigen::Matrix<double, M, M>& R, double gate, double& nis);
  bool healthy() const;
  void project();

  FilterConfig config_;
  bool initialized_ = false;
  StateVector x_ = StateVector::Zero();
  StateMatrix P_ = StateMatrix::Identity();
  StateVector x_saved_;
  StateMatrix P_saved_;
  InnovationStats tracks_, accel_, zupt_, fix_;
  int64_t predict_bad_ = 0, predict_numerical_ = 0;
};

}  // namespace polibot::odometry
