#pragma once
// Offline terrain learning on a Dataset: linear SVM one-vs-one with liblinear (standardized, C = 1,
// thesis Table 3.1), validity indices PC (Eqs. 3.23-3.24) and WB (Eqs. 3.25-3.27), the iterative
// feature selection of Fig. 3.8 (Table 3.5 parameters), cross-validation (window folds and
// run-grouped folds) and metrics. Deterministic: every random choice comes from explicit seeds.
#include <cstdint>
#include <string>
#include <vector>

#include "polibot/proprio/model.hpp"
#include "terrain_dataset.hpp"

namespace polibot::terrain {

struct TrainOptions {
  double C = 1.0;     // box constraint (Table 3.1)
  double eps = 0.01;  // liblinear dual stopping tolerance
  unsigned seed = 1;  // liblinear's coordinate-descent order uses rand(): seeded per pair
};

// Trains standardization + one-vs-one linear SVMs on `rows` with `features`. Pairs with a class
// absent from the training rows get w = 0 and a bias that always votes for the present class.
proprio::Model train_model(const Dataset& d, const std::vector<int>& rows,
                           const std::vector<int>& features, const TrainOptions& opt);

class Confusion {
 public:
  explicit Confusion(int k = 0) : k_(k), m_(static_cast<size_t>(k) * k, 0) {}
  void add(int truth, int pred) { ++m_[static_cast<size_t>(truth) * k_ + pred]; }
  void add(const Confusion& o);
  int64_t at(int truth, int pred) const { return m_[static_cast<size_t>(truth) * k_ + pred]; }
  int k() const { return k_; }
  int64_t total() const;
  double accuracy() const;
  double precision(int c) const;
  double recall(int c) const;
  double f1(int c) const;
  double macro_f1() const;

 private:
  int k_;
  std::vector<int64_t> m_;
};

// Fold index (0..k-1) per window: stratified by class, shuffled with seed.
std::vector<int> window_folds(const Dataset& d, int k, uint64_t seed);
// Fold index per window such that every run is in exactly one fold (runs dealt per class).
std::vector<int> grouped_folds(const Dataset& d, int k, uint64_t seed);

struct CvResult {
  Confusion confusion;       // summed over repeats and folds
  double accuracy_mean = 0;  // mean over repeats of the pooled accuracy
  double macro_f1_mean = 0;
  double train_ms = 0;            // mean time to train one model
  double test_us_per_window = 0;  // mean classification time per window (online Classifier)
  size_t model_bytes = 0;         // largest model file of the folds
};
// repeats x k-fold CV. grouped: run-grouped folds; else stratified window folds. Seeds
// seed + repeat.
CvResult cross_validate(const Dataset& d, const std::vector<int>& features, int k, int repeats,
                        bool grouped, uint64_t seed, const TrainOptions& opt);

// PC index per feature: |Pearson correlation| of the feature with the class value over the windows
// of each class pair, averaged over all pairs (Eqs. 3.23-3.24).
std::vector<double> pc_index(const Dataset& d, const std::vector<int>& features);
// WB^-1 per feature: SSB / (nCl * SSW) (Eqs. 3.25-3.27; m = number of classes).
std::vector<double> wb_inverse(const Dataset& d, const std::vector<int>& features);
// Features sorted by decreasing score (ties: lower feature index first).
std::vector<int> rank_by(const std::vector<int>& features, const std::vector<double>& score);

struct SelectionParams {    // thesis Table 3.5 (checked against thesis-reference.json in a test)
  int n_min = 3;            // best set starts with the first n_min - 1 ranked features
  double f1_min = 0.60;     // a candidate set must reach at least this macro F1
  double threshold = 0.05;  // accepted improvement of the macro F1 (absolute)
  int n_train = 5;          // 5-fold CV repetitions per candidate set
  int folds = 5;
  uint64_t seed = 1;
};
struct SelectionTrace {
  std::vector<int> selected;
  std::vector<double> f1_history;  // accepted F1 values
  int evaluated = 0;
};
// Fig. 3.8: iterate over the ranking, keep a feature only if it raises the CV macro F1 by >= th.
SelectionTrace select_features(const Dataset& d, const std::vector<int>& ranking,
                               const SelectionParams& p, const TrainOptions& opt,
                               const Progress& progress, const std::string& tag);
// Union of two selections, in order of first appearance.
std::vector<int> union_of(const std::vector<int>& a, const std::vector<int>& b);

}  // namespace polibot::terrain
