#pragma once
// Streaming windowed moments (thesis Eqs. 3.19-3.22: mean E, standard deviation sigma (the square
// root of Eq. 3.20's sigma^2), skewness Sk, kurtosis Ku; population definitions, 1/N) of C channels
// over the last N samples. Moment 2 is sigma, not sigma^2: the thesis text names the second moment
// "variance sigma" and the brief asks for std; on the vulpi data sigma also gives the linear SVM
// +0.5..1 point (std features are less heavy-tailed after standardization).
//
// O(1) per sample and channel, fixed memory (a ring of N*C doubles allocated in the constructor),
// numerically stable:
//  - power sums P_k = sum (x - c)^k, k = 1..4, are kept about a shifted origin c close to the
//    window mean, so the central moments are not the difference of huge raw sums;
//  - add/remove updates accumulate rounding error, so a second "fresh" accumulator sums the
//    incoming samples only (no subtraction). Every N samples it covers exactly the current window:
//    the running sums are replaced by it (exact re-anchor), re-expressed about the new window mean
//    (binomial shift, O(1)). Drift is therefore bounded by N add/remove steps, never grows with
//    the run length, and the worst-case cost per sample stays O(1) (unlike a periodic O(N)
//    recompute, which would put an O(N*C) spike into one 100 Hz tick).
// Degenerate windows (standard deviation <= 1e-12 x the signal level: rounding noise) report
// Sk = 0 and Ku = 0: higher moments of a constant are undefined and would be rounding noise.
#include <cstddef>
#include <cstdint>
#include <vector>

namespace polibot::proprio {

class WindowedMoments {
 public:
  // channels >= 1, window >= 2. Throws std::invalid_argument otherwise.
  WindowedMoments(int channels, int window);
  // Appends one sample (x[0..channels-1]); drops the oldest when the window is full. No allocation.
  void push(const double* x);
  // Samples currently in the window (<= window()).
  int count() const { return count_; }
  int window() const { return window_; }
  int channels() const { return channels_; }
  bool full() const { return count_ == window_; }
  // out = {mean, standard deviation, skewness, kurtosis} of channel ch over the samples in the
  // window. Precondition: count() >= 1.
  void moments(int ch, double out[4]) const;
  void reset();
  // Copies channel ch of the samples in the window, oldest first, to out[0..count()-1] (for the
  // spectral features computed at the hop). No allocation.
  void copy_window(int ch, double* out) const;

  // Reference: the same four moments computed from scratch (two passes over the window), O(N).
  void moments_from_scratch(int ch, double out[4]) const;

 private:
  struct Sums {
    double origin = 0, p1 = 0, p2 = 0, p3 = 0, p4 = 0;
  };
  static void add(Sums& s, double x);
  static void remove(Sums& s, double x);
  static void shift(Sums& s, double n, double new_origin);

  int channels_, window_;
  std::vector<double> ring_;  // window_ rows of channels_ values
  std::vector<Sums> running_, fresh_;
  int head_ = 0;  // row of the oldest sample
  int count_ = 0;
  int fresh_count_ = 0;
};

// Central moments -> {mean, standard deviation, skewness, kurtosis} with the degenerate-window rule
// above.
void finish_moments(double mean, double m2, double m3, double m4, double magnitude2, double out[4]);

// The four moments of one channel of a ring buffer of `window` rows (base: first value of the
// channel, stride: values per row), `count` samples with the oldest at row `head`, from scratch in
// two passes, O(count). Precondition: count >= 1.
void two_pass_moments(const double* base, std::size_t stride, int head, int count, int window,
                      double out[4]);

}  // namespace polibot::proprio
