#include "polibot/odometry/slip_ekf.hpp"

#include <algorithm>
#include <cmath>

namespace polibot::odometry {
namespace {
bool finite3(const double v[3]) {
  return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]);
}
// Physical plausibility limits of the inputs (beyond the CAN signal ranges = corrupt).
constexpr double kMaxRate = 10.0;    // rad/s
constexpr double kMaxForce = 100.0;  // m/s^2
constexpr double kMaxSpeed = 20.0;   // m/s, track surface
}  // namespace

void InnovationStats::count(UpdateResult r, double nis) {
  switch (r) {
    case UpdateResult::Fused:
      ++fused;
      last_nis = nis;
      sum_nis += nis;
      break;
    case UpdateResult::Gated:
      ++gated;
      last_nis = nis;
      break;
    case UpdateResult::Skipped:
      ++skipped;
      break;
    case UpdateResult::BadInput:
      ++bad_input;
      break;
    case UpdateResult::Numerical:
      ++numerical;
      break;
  }
}

SlipEkf::SlipEkf(const FilterConfig& config) : config_(config) {}

void SlipEkf::initialize(const InitialState& s) {
  x_.setZero();
  x_[kX] = s.x_m;
  x_[kY] = s.y_m;
  x_[kYaw] = wrap_angle(s.yaw_rad);
  x_[kRoll] = s.roll_rad;
  x_[kPitch] = s.pitch_rad;
  for (int i = 0; i < 3; ++i) x_[kBgx + i] = s.gyro_bias_rad_s[i];
  x_[kBax] = s.accel_bias_x_m_s2;
  StateVector d;
  d << s.position_std_m, s.position_std_m, s.yaw_std_rad, s.attitude_std_rad, s.attitude_std_rad,
      0.01, 0.05, s.slip_std, s.slip_std, s.gyro_bias_std_rad_s, s.gyro_bias_std_rad_s,
      s.gyro_bias_std_rad_s, s.accel_bias_std_m_s2;
  P_ = d.cwiseProduct(d).asDiagonal();
  initialized_ = healthy();
  if (!initialized_) {
    x_.setZero();
    P_.setIdentity();
  }
}

UpdateResult SlipEkf::predict(double dt, const double gyro[3]) {
  if (!initialized_) return UpdateResult::Skipped;
  if (!(dt > 0.0 && dt <= 1.0) || !finite3(gyro) || std::abs(gyro[0]) > kMaxRate ||
      std::abs(gyro[1]) > kMaxRate || std::abs(gyro[2]) > kMaxRate) {
    ++predict_bad_;
    return UpdateResult::BadInput;
  }
  x_saved_ = x_;
  P_saved_ = P_;
  const double p = gyro[0] - x_[kBgx], q = gyro[1] - x_[kBgy], r = gyro[2] - x_[kBgz];
  const double sf = std::sin(x_[kRoll]), cf = std::cos(x_[kRoll]);
  const double st = std::sin(x_[kPitch]), ct = std::cos(x_[kPitch]), tt = st / ct;
  const double sy = std::sin(x_[kYaw]), cy = std::cos(x_[kYaw]);
  const double v = x_[kV], a = x_[kA];
  const double tau = config_.accel_time_constant_s;
  const double qs = q * sf + r * cf;  // rate about the yaw-pitch plane
  // Continuous dynamics (Euler-rate kinematics, Eqs. 3.65-3.67 on a pitched body).
  StateVector xdot = StateVector::Zero();
  xdot[kX] = v * ct * cy;
  xdot[kY] = v * ct * sy;
  xdot[kRoll] = p + qs * tt;
  xdot[kPitch] = q * cf - r * sf;
  xdot[kYaw] = qs / ct;
  xdot[kV] = a;
  xdot[kA] = -a / tau;
  // Slips: random walk, or a Gauss-Markov process reverting to 0 (slip_time_constant_s > 0): the
  // common-mode slip is only weakly observable (accelerometer, fixes), the prior keeps it bounded.
  const double ts = config_.slip_time_constant_s;
  if (ts > 0) {
    xdot[kSlipL] = -x_[kSlipL] / ts;
    xdot[kSlipR] = -x_[kSlipR] / ts;
  }
  // Jacobian.
  StateMatrix J = StateMatrix::Zero();
  J(kX, kYaw) = -v * ct * sy;
  J(kX, kPitch) = -v * st * cy;
  J(kX, kV) = ct * cy;
  J(kY, kYaw) = v * ct * cy;
  J(kY, kPitch) = -v * st * sy;
  J(kY, kV) = ct * sy;
  // E maps body rates to Euler rates; d(euler)/d(bias) = -E.
  Eigen::Matrix3d E;
  E << 1.0, sf * tt, cf * tt,  //
      0.0, cf, -sf,            //
      0.0, sf / ct, cf / ct;
  const int att[3] = {kRoll, kPitch, kYaw};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) J(att[i], kBgx + j) = -E(i, j);
  J(kRoll, kRoll) = (q * cf - r * sf) * tt;
  J(kRoll, kPitch) = qs / (ct * ct);
  J(kPitch, kRoll) = -q * sf - r * cf;
  J(kYaw, kRoll) = (q * cf - r * sf) / ct;
  J(kYaw, kPitch) = qs * st / (ct * ct);
  J(kV, kA) = 1.0;
  J(kA, kA) = -1.0 / tau;
  if (ts > 0) J(kSlipL, kSlipL) = J(kSlipR, kSlipR) = -1.0 / ts;
  const StateMatrix F = StateMatrix::Identity() + J * dt;
  // Process noise.
  StateMatrix Q = StateMatrix::Zero();
  const double g2 = config_.gyro_noise_density * config_.gyro_noise_density;
  const Eigen::Matrix3d Qatt = E * E.transpose() * (g2 * dt);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) Q(att[i], att[j]) = Qatt(i, j);
  const double lat = config_.lateral_fraction * std::abs(v);
  const double qp =
      (lat * lat + config_.position_floor_density * config_.position_floor_density) * dt;
  Q(kX, kX) = qp;
  Q(kY, kY) = qp;
  Q(kV, kV) = config_.speed_density * config_.speed_density * dt;
  Q(kA, kA) = config_.jerk_density * config_.jerk_density * dt;
  const double qs2 = config_.slip_walk * config_.slip_walk * dt;
  Q(kSlipL, kSlipL) = qs2;
  Q(kSlipR, kSlipR) = qs2;
  const double qb = config_.gyro_bias_walk * config_.gyro_bias_walk * dt;
  Q(kBgx, kBgx) = qb;
  Q(kBgy, kBgy) = qb;
  Q(kBgz, kBgz) = qb;
  Q(kBax, kBax) = config_.accel_bias_walk * config_.accel_bias_walk * dt;
  x_ += xdot * dt;
  P_ = F * P_ * F.transpose() + Q;
  P_ = 0.5 * (P_ + P_.transpose());
  if (!healthy()) {
    x_ = x_saved_;
    P_ = P_saved_;
    ++predict_numerical_;
    return UpdateResult::Numerical;
  }
  project();
  return UpdateResult::Fused;
}

template <int M>
UpdateResult SlipEkf::fuse(const Eigen::Matrix<double, M, 1>& y,
                           const Eigen::Matrix<double, M, kStateSize>& H,
                           const Eigen::Matrix<double, M, M>& R, double gate, double& nis) {
  nis = 0.0;
  const Eigen::Matrix<double, M, M> S = H * P_ * H.transpose() + R;
  const Eigen::LLT<Eigen::Matrix<double, M, M>> llt(S);
  if (llt.info() != Eigen::Success) return UpdateResult::Numerical;
  nis = y.dot(llt.solve(y));
  if (!std::isfinite(nis)) {
    nis = 0.0;
    return UpdateResult::Numerical;
  }
  if (nis > gate) return UpdateResult::Gated;
  x_saved_ = x_;
  P_saved_ = P_;
  // K = P H^T S^-1, computed as (S^-1 H P)^T since S and P are symmetric.
  const Eigen::Matrix<double, kStateSize, M> K = llt.solve(H * P_).transpose();
  x_ += K * y;
  // Joseph form: keeps P symmetric positive definite under rounding.
  const StateMatrix IKH = StateMatrix::Identity() - K * H;
  P_ = IKH * P_ * IKH.transpose() + K * R * K.transpose();
  P_ = 0.5 * (P_ + P_.transpose());
  if (!healthy()) {
    x_ = x_saved_;
    P_ = P_saved_;
    return UpdateResult::Numerical;
  }
  project();
  return UpdateResult::Fused;
}

UpdateResult SlipEkf::update_tracks(double u_l, double u_r, double gyro_z, double h_l, double h_r) {
  if (!initialized_) return UpdateResult::Skipped;
  UpdateResult res = UpdateResult::BadInput;
  double nis = 0.0;
  if (std::isfinite(u_l) && std::isfinite(u_r) && std::isfinite(gyro_z) && std::isfinite(h_l) &&
      std::isfinite(h_r) && std::abs(u_l) <= kMaxSpeed && std::abs(u_r) <= kMaxSpeed &&
      std::abs(gyro_z) <= kMaxRate) {
    const double hb = 0.5 * config_.geometry.track_gauge_m;  // B / 2
    const double r = gyro_z - x_[kBgz];
    const double v = x_[kV];
    // h = v_x -/+ r B/2 - u (1 - S) = 0 (Eqs. 3.68-3.71 solved for the track speeds).
    Eigen::Vector2d y;
    y << -(v - r * hb - (1.0 - x_[kSlipL]) * u_l), -(v + r * hb - (1.0 - x_[kSlipR]) * u_r);
    Eigen::Matrix<double, 2, kStateSize> H = Eigen::Matrix<double, 2, kStateSize>::Zero();
    H(0, kV) = 1.0;
    H(0, kBgz) = hb;
    H(1, kV) = 1.0;
    H(1, kBgz) = -hb;
    // Below slip_min_speed the slip S = 1 - v / u is not observable (a mm/s of lag at a few cm/s
    // would read as 5 % slip and stay): the slip is held, only v and the bias are corrected.
    if (std::abs(h_l) >= config_.slip_min_speed_m_s) H(0, kSlipL) = h_l;
    if (std::abs(h_r) >= config_.slip_min_speed_m_s) H(1, kSlipR) = h_r;
    const double su = config_.track_speed_noise_m_s, sk = config_.kinematic_noise_m_s;
    const double sg = config_.gyro_noise_rad_s * hb;
    const double ol = 1.0 - x_[kSlipL], orr = 1.0 - x_[kSlipR];
    Eigen::Matrix2d R;
    R << sk * sk + ol * ol * su * su + sg * sg, -sg * sg,  //
        -sg * sg, sk * sk + orr * orr * su * su + sg * sg;
    const double sc = config_.common_slip_noise_m_s;
    if (sc > 0.0 && H(0, kSlipL) != 0.0 && H(1, kSlipR) != 0.0 &&
        std::abs(r) >= config_.common_slip_min_yaw_rate_rad_s) {
      // Third row, the common-mode prior: 0 = h_l S_l + h_r S_r (see FilterConfig). A stuck turn
      // on the spot (h_l = -h_r, S_l = S_r) satisfies it, so the hazard stays observable.
      Eigen::Vector3d y3(y[0], y[1], -(h_l * x_[kSlipL] + h_r * x_[kSlipR]));
      Eigen::Matrix<double, 3, kStateSize> H3 = Eigen::Matrix<double, 3, kStateSize>::Zero();
      H3.topRows<2>() = H;
      H3(2, kSlipL) = h_l;
      H3(2, kSlipR) = h_r;
      Eigen::Matrix3d R3 = Eigen::Matrix3d::Zero();
      R3.topLeftCorner<2, 2>() = R;
      R3(2, 2) = sc * sc;
      res = fuse<3>(y3, H3, R3, config_.gate_tracks, nis);
    } else {
      res = fuse<2>(y, H, R, config_.gate_tracks, nis);
    }
  }
  tracks_.count(res, nis);
  return res;
}

UpdateResult SlipEkf::update_accel(const double f[3], double gyro_z, bool tracks_steady) {
  if (!initialized_) return UpdateResult::Skipped;
  UpdateResult res = UpdateResult::BadInput;
  double nis = 0.0;
  if (finite3(f) && std::isfinite(gyro_z) && std::abs(f[0]) <= kMaxForce &&
      std::abs(f[1]) <= kMaxForce && std::abs(f[2]) <= kMaxForce && std::abs(gyro_z) <= kMaxRate) {
    const double g = config_.gravity_m_s2;
    const double norm = std::sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]);
    const double sf0 = std::sin(x_[kPitch]);
    if (!tracks_steady || std::abs(norm - g) > config_.hard_accel_threshold_m_s2) {
      // Accelerating (the tracks change speed, an impact, a bump): f is not a gravity reference
      // (tilt and acceleration are indistinguishable in f_x), but the forward axis still
      // measures a_x given the attitude: only a_x is corrected (what reveals a sudden stop).
      Eigen::Matrix<double, 1, 1> y;
      y << f[0] - (x_[kA] - g * sf0 + x_[kBax]);
      Eigen::Matrix<double, 1, kStateSize> H = Eigen::Matrix<double, 1, kStateSize>::Zero();
      H(0, kA) = 1.0;
      H(0, kBax) = 1.0;
      Eigen::Matrix<double, 1, 1> R;
      R << 4.0 * config_.accel_noise_m_s2 * config_.accel_noise_m_s2;
      res = fuse<1>(y, H, R, config_.gate_accel, nis);
      if (res == UpdateResult::Fused) res = UpdateResult::Skipped;  // counted as "dynamic"
      if (res == UpdateResult::Skipped) {
        accel_.count(res, nis);
        return UpdateResult::Fused;
      }
    } else {
      const double sf = std::sin(x_[kRoll]), cf = std::cos(x_[kRoll]);
      const double st = std::sin(x_[kPitch]), ct = std::cos(x_[kPitch]);
      const double r = gyro_z - x_[kBgz], v = x_[kV];
      // x and y axes only: the z axis carries g cos(roll) cos(pitch), whose sensitivity to small
      // angles is below a typical z bias (0.05 m/s^2 > g (1 - cos 4 deg)): fusing it drags the
      // pitch towards 0 (seen in the simulator).
      (void)cf;
      Eigen::Vector2d h;
      h << x_[kA] - g * st + x_[kBax], g * sf * ct + r * v;
      const Eigen::Vector2d y = Eigen::Vector2d(f[0], f[1]) - h;
      Eigen::Matrix<double, 2, kStateSize> H = Eigen::Matrix<double, 2, kStateSize>::Zero();
      H(0, kA) = 1.0;
      H(0, kPitch) = -g * ct;
      H(0, kBax) = 1.0;
      H(1, kRoll) = g * std::cos(x_[kRoll]) * ct;
      H(1, kPitch) = -g * sf * st;
      H(1, kV) = r;
      H(1, kBgz) = -v;
      const double s2 = config_.accel_noise_m_s2 * config_.accel_noise_m_s2;
      const Eigen::Matrix2d R = Eigen::Matrix2d::Identity() * s2;
      res = fuse<2>(y, H, R, config_.gate_accel, nis);
    }
  }
  accel_.count(res, nis);
  return res;
}

UpdateResult SlipEkf::update_zero_velocity(const double gyro[3]) {
  if (!initialized_) return UpdateResult::Skipped;
  UpdateResult res = UpdateResult::BadInput;
  double nis = 0.0;
  if (finite3(gyro) && std::abs(gyro[0]) <= kMaxRate && std::abs(gyro[1]) <= kMaxRate &&
      std::abs(gyro[2]) <= kMaxRate) {
    Eigen::Matrix<double, 5, 1> y;
    y << -x_[kV], -x_[kA], gyro[0] - x_[kBgx], gyro[1] - x_[kBgy], gyro[2] - x_[kBgz];
    Eigen::Matrix<double, 5, kStateSize> H = Eigen::Matrix<double, 5, kStateSize>::Zero();
    H(0, kV) = 1.0;
    H(1, kA) = 1.0;
    H(2, kBgx) = 1.0;
    H(3, kBgy) = 1.0;
    H(4, kBgz) = 1.0;
    const double sv = config_.zupt_speed_noise_m_s, sg = config_.gyro_noise_rad_s;
    Eigen::Matrix<double, 5, 1> d;
    d << sv * sv, 0.01, sg * sg, sg * sg, sg * sg;
    const Eigen::Matrix<double, 5, 5> R = d.asDiagonal();
    res = fuse<5>(y, H, R, 60.0, nis);  // 5 dof, p ~ 1e-11: only a moving rover fails it
  }
  zupt_.count(res, nis);
  return res;
}

UpdateResult SlipEkf::update_fix(const PoseFix& fix) {
  if (!initialized_) return UpdateResult::Skipped;
  UpdateResult res = UpdateResult::BadInput;
  double nis = 0.0;
  bool ok = std::isfinite(fix.x_m) && std::isfinite(fix.y_m) &&
            (!fix.has_yaw || std::isfinite(fix.yaw_rad));
  for (int i = 0; i < 3 && ok; ++i)
    for (int j = 0; j < 3; ++j) ok = ok && std::isfinite(fix.covariance[i][j]);
  if (ok && fix.has_yaw) {
    Eigen::Matrix3d R;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) R(i, j) = fix.covariance[i][j];
    const Eigen::LLT<Eigen::Matrix3d> llt(R);
    if (llt.info() == Eigen::Success && R.isApprox(R.transpose())) {
      Eigen::Vector3d y(fix.x_m - x_[kX], fix.y_m - x_[kY], wrap_angle(fix.yaw_rad - x_[kYaw]));
      Eigen::Matrix<double, 3, kStateSize> H = Eigen::Matrix<double, 3, kStateSize>::Zero();
      H(0, kX) = H(1, kY) = H(2, kYaw) = 1.0;
      res = fuse<3>(y, H, R, config_.gate_fix3, nis);
    }
  } else if (ok) {
    Eigen::Matrix2d R;
    R << fix.covariance[0][0], fix.covariance[0][1], fix.covariance[1][0], fix.covariance[1][1];
    const Eigen::LLT<Eigen::Matrix2d> llt(R);
    if (llt.info() == Eigen::Success && R.isApprox(R.transpose())) {
      Eigen::Vector2d y(fix.x_m - x_[kX], fix.y_m - x_[kY]);
      Eigen::Matrix<double, 2, kStateSize> H = Eigen::Matrix<double, 2, kStateSize>::Zero();
      H(0, kX) = H(1, kY) = 1.0;
      res = fuse<2>(y, H, R, config_.gate_fix2, nis);
    }
  }
  fix_.count(res, nis);
  return res;
}

bool SlipEkf::healthy() const {
  if (!x_.allFinite() || !P_.allFinite()) return false;
  for (int i = 0; i < kStateSize; ++i)
    if (!(P_(i, i) > 0.0)) return false;
  return std::abs(x_[kPitch]) < config_.max_abs_pitch_rad &&
         std::abs(x_[kRoll]) < config_.max_abs_pitch_rad;
}

void SlipEkf::project() {
  x_[kYaw] = wrap_angle(x_[kYaw]);
  x_[kSlipL] = std::clamp(x_[kSlipL], config_.slip_min, config_.slip_max);
  x_[kSlipR] = std::clamp(x_[kSlipR], config_.slip_min, config_.slip_max);
}

}  // namespace polibot::odometry
