#pragma once
// Small state machines around the filter: static alignment at start-up (gyro bias, roll, pitch
// from a stationary period) and the immobilization hazard (thesis section 5: slip close to 100 %
// means impending immobilization). No allocation, time from arguments.
#include <cstdint>

namespace polibot::odometry {

// Averages gyro and accelerometer samples while the rover is at rest.
class StaticAligner {
 public:
  // duration_s: rest time needed; restarts whenever add() is told the rover moves.
  explicit StaticAligner(double duration_s)
      : duration_us_(static_cast<int64_t>(duration_s * 1e6)) {}
  // Adds one sample at t_us; stationary = the tracks are at rest. Returns true once aligned.
  bool add(int64_t t_us, bool stationary, const double gyro[3], const double accel[3]);
  bool aligned() const { return aligned_; }
  void reset();
  int64_t restarts() const { return restarts_; }
  // Valid once aligned(): mean gyro (bias), roll and pitch from the mean specific force.
  void result(double gyro_bias[3], double& roll_rad, double& pitch_rad) const;
  double progress() const;  // 0..1 of the rest time collected

 private:
  int64_t duration_us_;
  int64_t start_us_ = -1, last_us_ = -1;
  double sum_g_[3] = {}, sum_f_[3] = {};
  int64_t n_ = 0, restarts_ = 0;
  bool aligned_ = false;
};

struct HazardConfig {
  double slip_level = 0.8;            // a track slip above this ...
  double hold_s = 2.0;                // ... for this long raises the hazard
  double clear_level = 0.5;           // the hazard clears when both slips fall below this
  double min_track_speed_m_s = 0.03;  // slip of a (nearly) stopped track is not evidence
};

class ImmobilizationMonitor {
 public:
  explicit ImmobilizationMonitor(const HazardConfig& c) : c_(c) {}
  // One update per step. Returns active().
  bool update(int64_t now_us, const double slip[2], const double track_speed_m_s[2]);
  bool active() const { return active_; }
  uint8_t tracks() const { return tracks_; }  // bit 0 left, bit 1 right: above the level now
  double above_s(int64_t now_us) const;       // how long a track has been above the level
  int64_t raised() const { return raised_; }  // times the hazard was raised

 private:
  HazardConfig c_;
  int64_t above_since_us_ = -1;
  bool active_ = false;
  uint8_t tracks_ = 0;
  int64_t raised_ = 0;
};

}  // namespace polibot::odometry
