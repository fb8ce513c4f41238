#pragma once
// Offline terrain learning on a Dataset: linear SVM one-vs-one with liblinear (standardized, C = 1,
// thesis Table 3.1), validity indices PC (Eqs. 3.23-3.24) and WB (Eqs. 3.25-3.27), the iterative
// feature selection of Fig. 3.8 (Table 3.5 parameters), cross-validation (window folds and
// run-grouped folds) and metrics. Deterministic: every random choice comes from explicit seeds.
#include <cstdint>
#include <string>
#include <vector>

#include "polibot/proprio/model.hpp"
#include "polibot/proprio/terrain_filter.hpp"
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
// Contiguous blocks: each run is cut into blocks of block_s seconds (by window start time); the
// blocks are shuffled and dealt to folds per class. A window belongs to the block of its start.
std::vector<int> block_folds(const Dataset& d, int k, uint64_t seed, double block_s = 5.0);

// Evaluation protocols. kBlocks also purges: a training window overlapping (in time, same run) any
// window of the test fold is left out of training, so no test window overlaps a training window.
enum class Protocol { kWindows, kBlocks, kRuns };
const char* protocol_name(Protocol p);  // "windows", "blocks", "runs"
std::vector<int> protocol_folds(const Dataset& d, Protocol p, int k, uint64_t seed);
// Training rows for test fold f among `rows` (all rows if empty), purged for kBlocks.
void split_fold(const Dataset& d, const std::vector<int>& fold, int f, Protocol p,
                const std::vector<int>& rows, std::vector<int>& train, std::vector<int>& test);

struct CvResult {
  Confusion confusion;         // summed over repeats and folds
  std::vector<int> predicted;  // out-of-fold prediction per window, first repeat (-1 untested)
  double accuracy_mean = 0;    // mean over repeats of the pooled accuracy
  double macro_f1_mean = 0;
  double train_ms = 0;            // mean time to train one model
  double test_us_per_window = 0;  // mean classification time per window (online Classifier)
  size_t model_bytes = 0;         // largest model file of the folds
};
// repeats x k-fold CV. grouped: run-grouped folds; else stratified window folds. Seeds
// seed + repeat.
CvResult cross_validate(const Dataset& d, const std::vector<int>& features, int k, int repeats,
                        bool grouped, uint64_t seed, const TrainOptions& opt);
// The same with any protocol, on a subset of rows (all if empty).
CvResult cross_validate(const Dataset& d, const std::vector<int>& features, int k, int repeats,
                        Protocol protocol, uint64_t seed, const TrainOptions& opt,
                        const std::vector<int>& rows = {});

// PC index per feature: |Pearson correlation| of the feature with the class value over the windows
// of each class pair, averaged over all pairs (Eqs. 3.23-3.24). rows: subset (all if empty).
std::vector<double> pc_index(const Dataset& d, const std::vector<int>& features,
                             const std::vector<int>& rows = {});
// WB^-1 per feature: SSB / (nCl * SSW) (Eqs. 3.25-3.27; m = number of classes).
std::vector<double> wb_inverse(const Dataset& d, const std::vector<int>& features,
                               const std::vector<int>& rows = {});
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

// Selection that selects (replaces Fig. 3.8's stopping rule, which stops at 2-4 features on real
// data where 30 do better): on the given training rows only, rank the candidate features by PC and
// by WB^-1 (computed on those rows), evaluate prefixes of each ranking (sizes 2, 3, 4, 6, 8, 12,
// ... all) by an inner CV (contiguous-block folds, so neighbouring windows do not inflate larger
// sets) and keep the smallest prefix whose macro F1 is within `tolerance` of the best one seen,
// among those whose model fits in kMaxModelBytes (plateau rule: extra features must pay).
struct PlateauParams {
  double tolerance = 0.01;  // macro F1 (absolute)
  int inner_folds = 3;
  int inner_repeats = 1;
  uint64_t seed = 1;
};
struct PlateauTrace {
  std::vector<int> selected;
  std::string ranking;  // "PC" or "WB"
  double f1 = 0, best_f1 = 0;
  std::vector<std::pair<int, double>> pc_curve, wb_curve;  // (prefix size, inner macro F1)
};
PlateauTrace select_plateau(const Dataset& d, const std::vector<int>& rows,
                            const std::vector<int>& candidates, const PlateauParams& p,
                            const TrainOptions& opt);

// Nested CV of the whole procedure (selection on each outer training fold only, then training,
// then test on the outer test fold): the honest figure of the configuration the tool ships.
CvResult nested_cross_validate(const Dataset& d, const std::vector<int>& candidates, int k,
                               int repeats, Protocol protocol, uint64_t seed,
                               const PlateauParams& p, const TrainOptions& opt,
                               std::vector<size_t>* selected_sizes = nullptr);

// Raw vs temporally filtered decisions (proprio::TerrainFilter) on out-of-fold predictions, windows
// in time order. per_run: the filter restarts at each run (contiguous runs). stitched: all runs
// concatenated in a seeded random order without restart (terrain switches between runs).
struct FilterResult {
  Confusion raw, filtered;
  int64_t switches = 0;  // true-class changes in the stream
};
FilterResult evaluate_filter(const Dataset& d, const std::vector<int>& predicted,
                             const proprio::TerrainFilterConfig& config, bool stitched,
                             uint64_t seed);

}  // namespace polibot::terrain
