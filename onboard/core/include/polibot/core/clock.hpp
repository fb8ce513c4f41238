#pragma once
// The only place time is read. Algorithms get time as arguments; processes get it from a Clock.
//  - SystemClock: CLOCK_MONOTONIC for periods, CLOCK_REALTIME for utime stamps.
//  - ManualClock: set explicitly — simulation time (from POLIBOT_CLOCK) or log time (replay).
#include <cstdint>

namespace polibot::core {

class Clock {
 public:
  virtual ~Clock() = default;
  // Current time, us.
  virtual int64_t now_us() const = 0;
  // True when time only advances through set() (simulation/log time).
  virtual bool is_external() const = 0;
};

class SystemClock final : public Clock {
 public:
  int64_t now_us() const override;  // CLOCK_REALTIME, us since epoch
  bool is_external() const override { return false; }
  static int64_t monotonic_us();  // CLOCK_MONOTONIC, us
};

// Time set from outside: sim time or log time. Never goes backwards (set() with an older time is
// ignored and counted).
class ManualClock final : public Clock {
 public:
  int64_t now_us() const override { return now_us_; }
  bool is_external() const override { return true; }
  void set(int64_t t_us) {
    if (t_us < now_us_) {
      ++backwards_;
      return;
    }
    now_us_ = t_us;
  }
  int64_t backwards_count() const { return backwards_; }

 private:
  int64_t now_us_ = 0;
  int64_t backwards_ = 0;
};

}  // namespace polibot::core
