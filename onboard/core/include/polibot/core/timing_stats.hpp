#pragma once
// Latency statistics over a report interval in fixed memory: a log-spaced histogram (1 us .. 10 s)
// gives p50/p99 without storing samples.
#include <array>
#include <cstdint>

namespace polibot::core {

class TimingStats {
 public:
  void add(int64_t duration_us);
  // Percentile (0..100) from the histogram; the bucket's upper edge, us. 0 when empty.
  int64_t percentile(double p) const;
  int64_t max_us() const { return max_; }
  int64_t count() const { return count_; }
  void reset();

 private:
  static constexpr int kBuckets = 140;  // 20 per decade over 7 decades
  static int bucket_of(int64_t us);
  static int64_t upper_edge(int bucket);
  std::array<int64_t, kBuckets> hist_{};
  int64_t count_ = 0;
  int64_t max_ = 0;
};

}  // namespace polibot::core
