#include "polibot/odometry/monitors.hpp"

#include <cmath>

namespace polibot::odometry {

bool StaticAligner::add(int64_t t, bool stationary, const double g[3], const double f[3]) {
  if (aligned_) return true;
  bool finite = true;
  for (int i = 0; i < 3; ++i) finite = finite && std::isfinite(g[i]) && std::isfinite(f[i]);
  if (!finite) return false;
  if (!stationary || (last_us_ >= 0 && t < last_us_)) {
    if (n_ > 0) ++restarts_;
    reset();
    return false;
  }
  if (start_us_ < 0) start_us_ = t;
  last_us_ = t;
  for (int i = 0; i < 3; ++i) {
    sum_g_[i] += g[i];
    sum_f_[i] += f[i];
  }
  ++n_;
  aligned_ = t - start_us_ >= duration_us_ && n_ >= 10;
  return aligned_;
}

void StaticAligner::reset() {
  start_us_ = last_us_ = -1;
  for (int i = 0; i < 3; ++i) sum_g_[i] = sum_f_[i] = 0.0;
  n_ = 0;
  aligned_ = false;
}

void StaticAligner::result(double bias[3], double& roll, double& pitch) const {
  const double n = n_ > 0 ? static_cast<double>(n_) : 1.0;
  double f[3];
  for (int i = 0; i < 3; ++i) {
    bias[i] = sum_g_[i] / n;
    f[i] = sum_f_[i] / n;
  }
  // f = g (-sin(pitch), sin(roll) cos(pitch), cos(roll) cos(pitch)) at rest.
  roll = std::atan2(f[1], f[2]);
  pitch = std::atan2(-f[0], std::sqrt(f[1] * f[1] + f[2] * f[2]));
}

double StaticAligner::progress() const {
  if (aligned_) return 1.0;
  if (start_us_ < 0 || duration_us_ <= 0) return 0.0;
  const double p = static_cast<double>(last_us_ - start_us_) / static_cast<double>(duration_us_);
  return p < 0 ? 0 : (p > 1 ? 1 : p);
}

bool ImmobilizationMonitor::update(int64_t now, const double slip[2], const double u[2]) {
  tracks_ = 0;
  bool any_below_clear = true;
  for (int s = 0; s < 2; ++s) {
    const bool moving = std::abs(u[s]) >= c_.min_track_speed_m_s;
    if (moving && slip[s] > c_.slip_level) tracks_ |= static_cast<uint8_t>(1u << s);
    if (moving && slip[s] >= c_.clear_level) any_below_clear = false;
  }
  if (tracks_) {
    if (above_since_us_ < 0) above_since_us_ = now;
  } else {
    above_since_us_ = -1;
  }
  if (!active_ && above_since_us_ >= 0 &&
      static_cast<double>(now - above_since_us_) >= c_.hold_s * 1e6) {
    active_ = true;
    ++raised_;
  } else if (active_ && any_below_clear) {
    active_ = false;
  }
  return active_;
}

double ImmobilizationMonitor::above_s(int64_t now) const {
  return above_since_us_ < 0 ? 0.0 : static_cast<double>(now - above_since_us_) * 1e-6;
}

}  // namespace polibot::odometry
