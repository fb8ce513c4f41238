#pragma once
// Standardization + linear SVM one-vs-one voting (thesis Table 3.1) on a Model. Fixed memory: the
// model is copied into fixed arrays at construction; classify() does not allocate.
#include <cstdint>

#include "polibot/proprio/model.hpp"
#include "polibot/proprio/signals.hpp"

namespace polibot::proprio {

enum class Reason : int8_t {  // values = terrain_class_t REASON_*
  kOk = 0,
  kWarmup = 1,
  kMissingSensor = 2,
  kStaleSensor = 3,
  kNotMoving = 4,
  kOutOfRange = 5,
  kNoModel = 6,
};
const char* reason_name(Reason r);

inline constexpr int kClassUnknown = -1;

struct Classification {
  int class_id = kClassUnknown;  // index into the model's classes, or kClassUnknown
  int8_t difficulty = kDifficultyUnknown;
  Reason reason = Reason::kNoModel;
  char reason_detail[96] = "no model";
  // votes of the winner / (n_classes - 1) times tanh of its smallest winning margin, 0..1.
  double confidence = 0;
  int n_classes = 0;
  int16_t votes[kMaxClasses] = {};
  int n_pairs = 0;
  double decision[kMaxPairs] = {};  // pair order (0,1),(0,2)..(1,2)..
  int n_features = 0;
  double features[kNumFeatures] = {};  // selected features, unstandardized
};

class Classifier {
 public:
  // max_abs_z: a standardized feature beyond +-max_abs_z means the input is outside anything the
  // model was trained on -> UNKNOWN (out of range) instead of a guess. Use infinity to disable.
  Classifier(const Model& model, double max_abs_z);
  // all_features: the 80 SiMj features of one window. Fills every field of out.
  void classify(const double* all_features, Classification& out) const;
  const Model& model() const { return model_; }

 private:
  Model model_;  // owns the vectors; copied once, read-only afterwards
  double max_abs_z_;
};

}  // namespace polibot::proprio
