#include "polibot/core/timing_stats.hpp"

#include <algorithm>
#include <cmath>

namespace polibot::core {

int TimingStats::bucket_of(int64_t us) {
  if (us <= 1) return 0;
  const int b = static_cast<int>(std::floor(std::log10(static_cast<double>(us)) * 20.0));
  return std::clamp(b, 0, kBuckets - 1);
}

int64_t TimingStats::upper_edge(int bucket) {
  return static_cast<int64_t>(std::ceil(std::pow(10.0, (bucket + 1) / 20.0)));
}

void TimingStats::add(int64_t duration_us) {
  ++hist_[bucket_of(duration_us)];
  ++count_;
  max_ = std::max(max_, duration_us);
}

int64_t TimingStats::percentile(double p) const {
  if (count_ == 0) return 0;
  const double target = std::clamp(p, 0.0, 100.0) / 100.0 * static_cast<double>(count_);
  int64_t seen = 0;
  for (int b = 0; b < kBuckets; ++b) {
    seen += hist_[b];
    if (static_cast<double>(seen) >= target && hist_[b] > 0) return std::min(upper_edge(b), max_);
  }
  return max_;
}

void TimingStats::reset() {
  hist_.fill(0);
  count_ = 0;
  max_ = 0;
}

}  // namespace polibot::core
