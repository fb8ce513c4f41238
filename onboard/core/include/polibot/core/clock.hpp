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

// Guards a stream of timestamps that should advance steadily (a simulation clock, the frames of a
// log). A sample is accepted when it lies in [last - max_back_us, last + max_jump_us] (last = the
// latest accepted time, which never decreases through accepted samples); otherwise it is rejected
// and counted as backwards or as a jump. After resync_after consecutive rejected samples that are
// consistent with each other (each within [-max_back_us, +max_jump_us] of the previous rejected
// one), the new time base is taken (kResync): that is a restarted source or a real gap in a log,
// not one bad stamp. The first sample is always accepted. O(1), no allocation.
class TimeGate {
 public:
  enum class Verdict { kAccepted, kBackwards, kJump, kResync };
  static constexpr int64_t kDefaultMaxJumpUs = 5000000;  // 5 s
  static constexpr int kDefaultResyncAfter = 10;
  explicit TimeGate(int64_t max_jump_us = kDefaultMaxJumpUs, int resync_after = kDefaultResyncAfter,
                    int64_t max_back_us = 0)
      : max_jump_us_(max_jump_us), max_back_us_(max_back_us), resync_after_(resync_after) {}
  Verdict check(int64_t t) {
    if (!started_) {
      started_ = true;
      last_ = t;
      return Verdict::kAccepted;
    }
    if (near(t, last_)) {
      if (t > last_) last_ = t;
      candidates_ = 0;
      return Verdict::kAccepted;
    }
    const Verdict v = t < last_ ? Verdict::kBackwards : Verdict::kJump;
    (v == Verdict::kBackwards ? backwards_ : jumps_)++;
    candidates_ = candidates_ > 0 && near(t, candidate_) ? candidates_ + 1 : 1;
    candidate_ = t;
    if (candidates_ >= resync_after_) {
      candidates_ = 0;
      last_ = t;
      ++resyncs_;
      return Verdict::kResync;
    }
    return v;
  }
  bool started() const { return started_; }
  int64_t last() const { return last_; }
  int64_t max_jump_us() const { return max_jump_us_; }
  int64_t backwards() const { return backwards_; }
  int64_t jumps() const { return jumps_; }
  int64_t resyncs() const { return resyncs_; }

 private:
  bool near(int64_t t, int64_t ref) const {
    // Differences in uint64: exact for any pair of int64 times (no signed overflow).
    const uint64_t d = t >= ref ? static_cast<uint64_t>(t) - static_cast<uint64_t>(ref)
                                : static_cast<uint64_t>(ref) - static_cast<uint64_t>(t);
    return d <= static_cast<uint64_t>(t >= ref ? max_jump_us_ : max_back_us_);
  }
  int64_t max_jump_us_, max_back_us_;
  int resync_after_;
  bool started_ = false;
  int64_t last_ = 0, candidate_ = 0;
  int candidates_ = 0;
  int64_t backwards_ = 0, jumps_ = 0, resyncs_ = 0;
};

// Time set from outside: sim time or log time. Never goes backwards and never jumps further than
// the gate's bound (such a set() is ignored and counted); see TimeGate for the resynchronisation
// after a consistent run of rejected times (the only way the time moves back or leaps).
class ManualClock final : public Clock {
 public:
  explicit ManualClock(int64_t max_jump_us = INT64_MAX / 4) : gate_(max_jump_us) {}
  int64_t now_us() const override { return now_us_; }
  bool is_external() const override { return true; }
  TimeGate::Verdict set(int64_t t_us) {
    const TimeGate::Verdict v = gate_.check(t_us);
    if (v == TimeGate::Verdict::kAccepted || v == TimeGate::Verdict::kResync)
      now_us_ = gate_.last();
    return v;
  }
  int64_t backwards_count() const { return gate_.backwards(); }
  int64_t jump_count() const { return gate_.jumps(); }
  int64_t resync_count() const { return gate_.resyncs(); }

 private:
  TimeGate gate_;
  int64_t now_us_ = 0;
};

}  // namespace polibot::core
