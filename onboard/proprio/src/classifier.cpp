#include "polibot/proprio/classifier.hpp"

#include <cmath>
#include <cstdio>

namespace polibot::proprio {

const char* reason_name(Reason r) {
  switch (r) {
    case Reason::kOk:
      return "ok";
    case Reason::kWarmup:
      return "warm-up";
    case Reason::kMissingSensor:
      return "missing sensor";
    case Reason::kStaleSensor:
      return "stale sensor";
    case Reason::kNotMoving:
      return "not moving";
    case Reason::kOutOfRange:
      return "out of range";
    case Reason::kNoModel:
      return "no model";
  }
  return "?";
}

Classifier::Classifier(const Model& model, double max_abs_z)
    : model_(model), max_abs_z_(max_abs_z) {
  model_.validate();
}

void Classifier::classify(const double* all, Classification& out) const {
  const int k = model_.n_classes(), nf = model_.n_features(), np = model_.n_pairs();
  out.n_classes = k;
  out.n_pairs = np;
  out.n_features = nf;
  out.class_id = kClassUnknown;
  out.difficulty = kDifficultyUnknown;
  out.confidence = 0;
  double z[kNumFeatures];
  for (int f = 0; f < nf; ++f) {
    const double x = all[model_.feature_index[f]];
    out.features[f] = x;
    z[f] = (x - model_.mean[f]) / model_.scale[f];  // standardization (Table 3.1)
  }
  for (int c = 0; c < k; ++c) out.votes[c] = 0;
  double favour[kMaxClasses] = {};
  int p = 0;
  for (int i = 0; i < k; ++i) {
    for (int j = i + 1; j < k; ++j, ++p) {
      const float* w = &model_.weights[static_cast<size_t>(p) * nf];
      double d = model_.bias[p];
      for (int f = 0; f < nf; ++f) d += w[f] * z[f];
      out.decision[p] = d;
      ++out.votes[d > 0 ? i : j];
      favour[i] += d;
      favour[j] -= d;
    }
  }
  for (int f = 0; f < nf; ++f) {
    if (!(std::fabs(z[f]) <= max_abs_z_)) {
      char name[8];
      feature_name(model_.feature_index[f], name);
      out.reason = Reason::kOutOfRange;
      std::snprintf(out.reason_detail, sizeof out.reason_detail,
                    "feature %s is %.1f sd from the training mean (limit %.1f)", name, z[f],
                    max_abs_z_);
      return;
    }
  }
  // Most votes wins; a tie goes to the class with the larger summed decision value in its favour.
  int best = 0;
  for (int c = 1; c < k; ++c)
    if (out.votes[c] > out.votes[best] ||
        (out.votes[c] == out.votes[best] && favour[c] > favour[best]))
      best = c;
  // Confidence: share of possible votes times tanh of the smallest margin among the winner's pairs.
  double min_margin = 1e300;
  p = 0;
  for (int i = 0; i < k; ++i)
    for (int j = i + 1; j < k; ++j, ++p) {
      if (i == best) min_margin = std::fmin(min_margin, out.decision[p]);
      if (j == best) min_margin = std::fmin(min_margin, -out.decision[p]);
    }
  out.class_id = best;
  out.difficulty = model_.difficulty[best];
  out.confidence =
      (static_cast<double>(out.votes[best]) / (k - 1)) * std::tanh(std::fmax(min_margin, 0.0));
  out.reason = Reason::kOk;
  std::snprintf(out.reason_detail, sizeof out.reason_detail, "ok");
}

}  // namespace polibot::proprio
