#pragma once
// Recursive Bayes (HMM forward) filter over consecutive window decisions: terrain persists, so a
// single wrong window should not flip the published class. Not in the thesis (it classifies each
// window alone). Fixed memory (kMaxClasses beliefs), no allocation, deterministic.
//
// Hidden state: the true class c_t of window t, K classes. Per hop (one window):
//   predict  b'_i = (1 - p) b_i + p (1 - b_i) / (K - 1)        p = switch_probability per hop
//   update   b_i  ∝ b'_i * L_i,  L_i = a if i == raw decision else (1 - a) / (K - 1)
//            a = hit_probability (probability that the raw SVM decision is right)
// An UNKNOWN raw decision skips the update (the belief relaxes towards uniform). The filtered
// class is argmax b (ties: lowest index), UNKNOWN until the first classified window and again when
// max b falls below 1/K + 1e-9 (no information left).
#include <cstdint>

#include "polibot/proprio/model.hpp"

namespace polibot::proprio {

struct TerrainFilterConfig {
  double switch_probability = 0.05;  // p, per window hop, 0 < p < 1 - 1/K
  double hit_probability = 0.8;      // a, 1/K < a < 1
};

class TerrainFilter {
 public:
  // n_classes 2..kMaxClasses. Throws std::invalid_argument on out-of-range parameters.
  TerrainFilter(int n_classes, const TerrainFilterConfig& config);
  // One window: raw = class index or -1 (UNKNOWN). Returns the filtered class (or -1).
  int update(int raw);
  void reset();
  int filtered_class() const { return filtered_; }
  // Posterior of the filtered class (0 when UNKNOWN).
  double probability() const { return filtered_ < 0 ? 0.0 : belief_[filtered_]; }
  const double* belief() const { return belief_; }
  int n_classes() const { return k_; }

 private:
  int k_;
  TerrainFilterConfig config_;
  double belief_[kMaxClasses] = {};
  int filtered_ = -1;
};

}  // namespace polibot::proprio
