#pragma once
// Helpers shared by the proprio tests.
#include <string>
#include <vector>

#include "polibot/proprio/model.hpp"
#include "polibot/proprio/signals.hpp"

namespace polibot::proprio::testing {

// A hand-made model: classes separated along one feature (standardized value thresholds).
// Pair (i,j) decision = z - (i + j + 1) / 2 * spacing scaled so that class c sits at z = c*spacing.
inline Model one_feature_model(int feature, const std::vector<std::string>& classes, float mean,
                               float scale, int window = 200, int hop = 100, float rate = 100) {
  Model m;
  m.signal_table_crc = signal_table_crc();
  m.signal_mask = (1u << kNumSignals) - 1;
  m.window_samples = window;
  m.hop_samples = hop;
  m.rate_hz = rate;
  m.class_names = classes;
  for (const auto& c : classes) m.difficulty.push_back(difficulty_for_class_name(c));
  m.feature_index = {static_cast<uint8_t>(feature)};
  m.mean = {mean};
  m.scale = {scale};
  const int k = static_cast<int>(classes.size());
  for (int i = 0; i < k; ++i)
    for (int j = i + 1; j < k; ++j) {
      // class c expected at z = c: vote i when z is closer to i than to j (i < j): d = (i+j)/2 - z
      m.weights.push_back(-1.0f);
      m.bias.push_back(0.5f * (i + j));
    }
  return m;
}

}  // namespace polibot::proprio::testing
