#include "polibot/proprio/windowed_moments.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace polibot::proprio {

WindowedMoments::WindowedMoments(int channels, int window) : channels_(channels), window_(window) {
  if (channels < 1) throw std::invalid_argument("WindowedMoments: channels must be >= 1");
  if (window < 2) throw std::invalid_argument("WindowedMoments: window must be >= 2 samples");
  ring_.assign(static_cast<size_t>(channels) * window, 0.0);
  running_.assign(channels, Sums{});
  fresh_.assign(channels, Sums{});
}

void WindowedMoments::reset() {
  head_ = count_ = fresh_count_ = 0;
  for (auto& s : running_) s = Sums{};
  for (auto& s : fresh_) s = Sums{};
}

void WindowedMoments::add(Sums& s, double x) {
  const double d = x - s.origin, d2 = d * d;
  s.p1 += d;
  s.p2 += d2;
  s.p3 += d2 * d;
  s.p4 += d2 * d2;
}

void WindowedMoments::remove(Sums& s, double x) {
  const double d = x - s.origin, d2 = d * d;
  s.p1 -= d;
  s.p2 -= d2;
  s.p3 -= d2 * d;
  s.p4 -= d2 * d2;
}

// Re-expresses power sums about new_origin: sum (x-c')^k = sum_j C(k,j) P_j (-delta)^(k-j).
void WindowedMoments::shift(Sums& s, double n, double new_origin) {
  const double e = -(new_origin - s.origin);
  const double e2 = e * e, e3 = e2 * e, e4 = e2 * e2;
  const double p1 = s.p1, p2 = s.p2, p3 = s.p3, p4 = s.p4;
  s.p1 = p1 + n * e;
  s.p2 = p2 + 2 * e * p1 + n * e2;
  s.p3 = p3 + 3 * e * p2 + 3 * e2 * p1 + n * e3;
  s.p4 = p4 + 4 * e * p3 + 6 * e2 * p2 + 4 * e3 * p1 + n * e4;
  s.origin = new_origin;
}

void WindowedMoments::push(const double* x) {
  const bool was_full = count_ == window_;
  const int row = was_full ? head_ : (head_ + count_) % window_;
  double* slot = &ring_[static_cast<size_t>(row) * channels_];
  if (count_ == 0) {  // first sample: anchor both origins on it
    for (int c = 0; c < channels_; ++c) running_[c].origin = fresh_[c].origin = x[c];
  }
  for (int c = 0; c < channels_; ++c) {
    if (was_full) remove(running_[c], slot[c]);
    slot[c] = x[c];
    add(running_[c], x[c]);
    add(fresh_[c], x[c]);
  }
  if (was_full) {
    head_ = (head_ + 1) % window_;
  } else {
    ++count_;
  }
  if (++fresh_count_ == window_) {
    // The fresh sums hold exactly the current window: re-anchor on them about its mean.
    const double n = window_;
    for (int c = 0; c < channels_; ++c) {
      Sums s = fresh_[c];
      shift(s, n, s.origin + s.p1 / n);
      running_[c] = s;
      fresh_[c] = Sums{};
      fresh_[c].origin = s.origin;
    }
    fresh_count_ = 0;
  }
}

void finish_moments(double mean, double m2, double m3, double m4, double magnitude2,
                    double out[4]) {
  out[0] = mean;
  const double var = m2 > 0 ? m2 : 0.0;
  out[1] = std::sqrt(var);                        // sigma (Eq. 3.20 gives sigma^2)
  if (!(var > 1e-24 * magnitude2) || var <= 0) {  // sd <= 1e-12 |level|: rounding only
    out[2] = 0.0;
    out[3] = 0.0;
    return;
  }
  const double inv_var = 1.0 / var;
  out[2] = m3 * inv_var * std::sqrt(inv_var);  // Sk, Eq. 3.21
  out[3] = m4 * inv_var * inv_var;             // Ku, Eq. 3.22
}

void WindowedMoments::moments(int ch, double out[4]) const {
  const Sums& s = running_[ch];
  const double inv_n = 1.0 / count_;
  const double d = s.p1 * inv_n, a2 = s.p2 * inv_n, a3 = s.p3 * inv_n, a4 = s.p4 * inv_n;
  const double d2 = d * d;
  const double m2 = a2 - d2;  // Eq. 3.20
  const double m3 = a3 - 3 * d * a2 + 2 * d2 * d;
  const double m4 = a4 - 4 * d * a3 + 6 * d2 * a2 - 3 * d2 * d2;
  const double mean = s.origin + d;  // Eq. 3.19
  finish_moments(mean, m2, m3, m4, mean * mean + (m2 > 0 ? m2 : 0), out);
}

void two_pass_moments(const double* base, std::size_t stride, int head, int count, int window,
                      double out[4]) {
  // Two passes over the ring, in its two contiguous segments (no per-element modulo).
  const int n = count;
  const int first = std::min(n, window - head);
  double sum = 0;
  for (int i = 0; i < first; ++i) sum += base[(head + i) * stride];
  for (int i = 0; i < n - first; ++i) sum += base[i * stride];
  const double mean = sum / n;
  double m2 = 0, m3 = 0, m4 = 0;
  auto acc = [&](double x) {
    const double d = x - mean, d2 = d * d;
    m2 += d2;
    m3 += d2 * d;
    m4 += d2 * d2;
  };
  for (int i = 0; i < first; ++i) acc(base[(head + i) * stride]);
  for (int i = 0; i < n - first; ++i) acc(base[i * stride]);
  m2 /= n;
  m3 /= n;
  m4 /= n;
  finish_moments(mean, m2, m3, m4, mean * mean + m2, out);
}

void WindowedMoments::copy_window(int ch, double* out) const {
  for (int i = 0; i < count_; ++i)
    out[i] = ring_[static_cast<size_t>((head_ + i) % window_) * channels_ + ch];
}

void WindowedMoments::moments_from_scratch(int ch, double out[4]) const {
  two_pass_moments(ring_.data() + ch, static_cast<size_t>(channels_), head_, count_, window_, out);
}

}  // namespace polibot::proprio
