#pragma once
// Spectral shape of one signal over one window (features SiF1..SiF8, see signals.hpp). Not part of
// the thesis, which classifies on the four moments only: terrain texture shows up mostly as
// vibration, i.e. in how the signal's power is spread over frequency, which moments cannot see.
//
// Definition, window x_0..x_{N-1} (oldest first), sample rate fs, Nyquist f_N = fs/2:
//   y_i = x_i - mean(x)                                   (the mean is feature SiM1 already)
//   F8  zero-crossing rate = #{i : y_i * y_{i+1} < 0} / (N - 1)              (time domain)
//   Y_k = FFT(h .* y)_k, h = periodic Hann window, P_k = |Y_k|^2 / sum(h^2), k = 1..floor(N/2)
//   f_k = k fs / N (DC, k = 0, excluded)
//   F1..F5 log10(1e-12 + sum of P_k with f_k in band b) / unit^2, bands (fractions of f_N):
//          (0, 1/16], (1/16, 1/8], (1/8, 1/4], (1/4, 1/2], (1/2, 1]  (octaves, then two halves)
//   F6  spectral centroid  = sum f_k P_k / sum P_k, in units of f_N (0..1); 0 if sum P_k = 0
//   F7  85 % roll-off      = smallest f_k with cumulative power >= 0.85 sum P_k, in units of f_N
// Bands, centroid and roll-off are relative to f_N so one definition serves every sample rate
// (the model file stores rate and window, and polibot-proprio refuses a mismatch).
//
// FFT: Eigen's FFT module (unsupported/Eigen/FFT, kissfft backend, header-only, any N). Its plan
// and scratch buffers are created in the constructor (a warm-up transform of size N); compute()
// then reuses them and does not allocate. Cost O(N log N) per signal, run once per hop.
#include <complex>
#include <cstdint>
#include <memory>
#include <vector>

#include "polibot/proprio/signals.hpp"

namespace polibot::proprio {

class SpectralFeatures {
 public:
  // window >= 4 samples. Throws std::invalid_argument otherwise.
  explicit SpectralFeatures(int window);
  ~SpectralFeatures();
  SpectralFeatures(const SpectralFeatures&) = delete;
  SpectralFeatures& operator=(const SpectralFeatures&) = delete;
  // x: window() samples, oldest first. out: the kNumSpectral features above. No allocation; never
  // NaN/inf for finite input.
  void compute(const double* x, double out[kNumSpectral]);
  int window() const { return window_; }

 private:
  struct Fft;
  int window_;
  std::unique_ptr<Fft> fft_;
  std::vector<double> hann_, y_;
  std::vector<std::complex<double>> spectrum_;
  double hann_energy_ = 0;
};

// Reference: the same features with a direct O(N^2) DFT (no FFT library), for tests.
void spectral_features_reference(const double* x, int n, double out[kNumSpectral]);

}  // namespace polibot::proprio
