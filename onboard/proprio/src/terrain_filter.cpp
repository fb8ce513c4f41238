#include "polibot/proprio/terrain_filter.hpp"

#include <stdexcept>

namespace polibot::proprio {

TerrainFilter::TerrainFilter(int n_classes, const TerrainFilterConfig& config)
    : k_(n_classes), config_(config) {
  if (n_classes < 2 || n_classes > kMaxClasses)
    throw std::invalid_argument("TerrainFilter: n_classes must be 2..8");
  const double uniform = 1.0 / n_classes;
  if (!(config.switch_probability > 0 && config.switch_probability < 1 - uniform))
    throw std::invalid_argument("TerrainFilter: switch_probability must be in (0, 1 - 1/K)");
  if (!(config.hit_probability > uniform && config.hit_probability < 1))
    throw std::invalid_argument("TerrainFilter: hit_probability must be in (1/K, 1)");
  reset();
}

void TerrainFilter::reset() {
  for (int i = 0; i < k_; ++i) belief_[i] = 1.0 / k_;
  filtered_ = -1;
}

int TerrainFilter::update(int raw) {
  const double p = config_.switch_probability, a = config_.hit_probability;
  const double miss = (1 - a) / (k_ - 1);
  double total = 0;
  for (int i = 0; i < k_; ++i) {
    double b = (1 - p) * belief_[i] + p * (1 - belief_[i]) / (k_ - 1);  // predict
    if (raw >= 0 && raw < k_) b *= (i == raw ? a : miss);               // update
    belief_[i] = b;
    total += b;
  }
  int best = 0;
  for (int i = 0; i < k_; ++i) {
    belief_[i] /= total;  // total > 0: every factor above is > 0
    if (belief_[i] > belief_[best]) best = i;
  }
  if (raw >= 0 || filtered_ >= 0) filtered_ = belief_[best] > 1.0 / k_ + 1e-9 ? best : -1;
  return filtered_;
}

}  // namespace polibot::proprio
