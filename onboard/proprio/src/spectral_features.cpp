#include "polibot/proprio/spectral_features.hpp"

#include <cmath>
#include <stdexcept>
#include <unsupported/Eigen/FFT>

namespace polibot::proprio {
namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kBandEdges[6] = {0.0, 1.0 / 16, 1.0 / 8, 1.0 / 4, 1.0 / 2, 1.0};  // of f_N
constexpr double kRolloff = 0.85;
constexpr double kLogFloor = 1e-12;

double hann(int i, int n) { return 0.5 - 0.5 * std::cos(2 * kPi * i / n); }  // periodic Hann

// Mean removal and zero-crossing rate; y gets x - mean, level2 = mean of x^2.
double demean_zcr(const double* x, int n, double* y, double& level2) {
  double mean = 0;
  level2 = 0;
  for (int i = 0; i < n; ++i) {
    mean += x[i];
    level2 += x[i] * x[i];
  }
  mean /= n;
  level2 /= n;
  int crossings = 0;
  for (int i = 0; i < n; ++i) {
    y[i] = x[i] - mean;
    if (i > 0 && y[i - 1] * y[i] < 0) ++crossings;
  }
  return static_cast<double>(crossings) / (n - 1);
}

// Features from the one-sided power spectrum p[1..n/2] (p[0] unused). A spectrum at rounding-noise
// level (total power <= 1e-20 x the signal's mean square: a constant window) counts as zero, so
// its shape features are 0 rather than the shape of rounding noise.
void finish(const double* p, int n, double zcr, double level2, double out[kNumSpectral]) {
  const int half = n / 2;
  double band[5] = {}, total = 0, moment = 0;
  for (int k = 1; k <= half; ++k) {
    const double f = 2.0 * k / n;  // f_k / f_N
    int b = 0;
    while (b < 4 && f > kBandEdges[b + 1]) ++b;
    band[b] += p[k];
    total += p[k];
    moment += f * p[k];
  }
  if (!(total > 1e-20 * level2 * n)) {
    for (double& b : band) b = 0;
    total = 0;
  }
  for (int b = 0; b < 5; ++b) out[b] = std::log10(kLogFloor + band[b]);
  out[5] = total > 0 ? moment / total : 0.0;
  double rolloff = 0, cum = 0;
  if (total > 0)
    for (int k = 1; k <= half; ++k) {
      cum += p[k];
      if (cum >= kRolloff * total) {
        rolloff = 2.0 * k / n;
        break;
      }
    }
  out[6] = rolloff;
  out[7] = zcr;
}
}  // namespace

struct SpectralFeatures::Fft {
  Eigen::FFT<double> fft;
  Fft() { fft.SetFlag(Eigen::FFT<double>::HalfSpectrum); }
};

SpectralFeatures::SpectralFeatures(int window) : window_(window) {
  if (window < 4) throw std::invalid_argument("SpectralFeatures: window must be >= 4 samples");
  fft_ = std::make_unique<Fft>();
  hann_.resize(window);
  y_.assign(window, 0.0);
  spectrum_.assign(window / 2 + 1, {0.0, 0.0});
  for (int i = 0; i < window; ++i) {
    hann_[i] = hann(i, window);
    hann_energy_ += hann_[i] * hann_[i];
  }
  // Warm-up: kissfft builds its plan, twiddles and scratch buffers on the first transform.
  fft_->fft.fwd(spectrum_.data(), y_.data(), window);
}

SpectralFeatures::~SpectralFeatures() = default;

void SpectralFeatures::compute(const double* x, double out[kNumSpectral]) {
  const int n = window_;
  double level2 = 0;
  const double zcr = demean_zcr(x, n, y_.data(), level2);
  for (int i = 0; i < n; ++i) y_[i] *= hann_[i];
  fft_->fft.fwd(spectrum_.data(), y_.data(), n);
  // Power in place of y_ (free after the transform): y_[k] = P_k, k = 1..n/2.
  for (int k = 1; k <= n / 2; ++k) y_[k] = std::norm(spectrum_[k]) / hann_energy_;
  finish(y_.data(), n, zcr, level2, out);
}

void spectral_features_reference(const double* x, int n, double out[kNumSpectral]) {
  std::vector<double> y(n), p(n / 2 + 1, 0.0);
  double level2 = 0;
  const double zcr = demean_zcr(x, n, y.data(), level2);
  double energy = 0;
  for (int i = 0; i < n; ++i) {
    y[i] *= hann(i, n);
    energy += hann(i, n) * hann(i, n);
  }
  for (int k = 1; k <= n / 2; ++k) {
    double re = 0, im = 0;
    for (int i = 0; i < n; ++i) {
      const double a = -2 * kPi * static_cast<double>(k) * i / n;
      re += y[i] * std::cos(a);
      im += y[i] * std::sin(a);
    }
    p[k] = (re * re + im * im) / energy;
  }
  finish(p.data(), n, zcr, level2, out);
}

}  // namespace polibot::proprio
