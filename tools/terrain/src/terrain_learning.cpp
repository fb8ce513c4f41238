#include "terrain_learning.hpp"

#include <linear.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <map>
#include <numeric>
#include <random>
#include <stdexcept>

#include "polibot/proprio/classifier.hpp"

using namespace polibot::proprio;

namespace polibot::terrain {
namespace {
void quiet(const char*) {}

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

// One binary liblinear problem: +1 for class a, -1 for class b. Returns w (nf) and bias.
void train_pair(const std::vector<std::vector<double>>& z, const std::vector<int>& y, int a, int b,
                const TrainOptions& opt, std::vector<float>& w_out, float& b_out) {
  const int nf = z.empty() ? 0 : static_cast<int>(z[0].size());
  std::vector<int> idx;
  for (size_t i = 0; i < y.size(); ++i)
    if (y[i] == a || y[i] == b) idx.push_back(static_cast<int>(i));
  std::vector<double> labels;
  std::vector<feature_node> nodes;
  nodes.reserve(idx.size() * (nf + 2));
  std::vector<size_t> starts;
  for (int i : idx) {
    starts.push_back(nodes.size());
    for (int f = 0; f < nf; ++f) nodes.push_back({f + 1, z[i][f]});
    nodes.push_back({nf + 1, 1.0});  // bias term (prob.bias = 1)
    nodes.push_back({-1, 0.0});
    labels.push_back(y[i] == a ? 1.0 : -1.0);
  }
  std::vector<feature_node*> x;
  for (size_t s : starts) x.push_back(&nodes[s]);
  problem prob{};
  prob.l = static_cast<int>(idx.size());
  prob.n = nf + 1;
  prob.y = labels.data();
  prob.x = x.data();
  prob.bias = 1.0;
  parameter param{};
  param.solver_type = L2R_L1LOSS_SVC_DUAL;  // hinge loss: the classical soft-margin SVM (3.3-3.5)
  param.C = opt.C;
  param.eps = opt.eps;
  param.p = 0.1;
  set_print_string_function(quiet);
  std::srand(opt.seed);  // liblinear shuffles with rand(): make it reproducible
  model* m = train(&prob, &param);
  const double sign = (m->label[0] == 1) ? 1.0 : -1.0;  // decision > 0 means label[0]
  w_out.resize(nf);
  for (int f = 0; f < nf; ++f) w_out[f] = static_cast<float>(sign * m->w[f]);
  b_out = static_cast<float>(sign * m->w[nf]);
  free_and_destroy_model(&m);
}
}  // namespace

Model train_model(const Dataset& d, const std::vector<int>& rows, const std::vector<int>& features,
                  const TrainOptions& opt) {
  const int k = static_cast<int>(d.class_names.size());
  const int nf = static_cast<int>(features.size());
  if (nf < 1) throw std::runtime_error("train: no features");
  Model m;
  m.signal_table_crc = signal_table_crc();
  m.signal_mask = d.signal_mask;
  m.spectral_def_crc = spectral_definition_crc();
  m.window_samples = static_cast<uint32_t>(d.window_samples);
  m.hop_samples = static_cast<uint32_t>(d.hop_samples);
  m.rate_hz = static_cast<float>(d.rate_hz);
  m.class_names = d.class_names;
  for (const auto& c : d.class_names) m.difficulty.push_back(difficulty_for_class_name(c));
  for (int f : features) m.feature_index.push_back(static_cast<uint8_t>(f));
  // Standardization (Table 3.1): mean and population standard deviation of the training rows.
  for (int fi = 0; fi < nf; ++fi) {
    double s = 0, s2 = 0;
    for (int r : rows) s += d.windows[r].features[features[fi]];
    const double mean = s / std::max<size_t>(1, rows.size());
    for (int r : rows) {
      const double e = d.windows[r].features[features[fi]] - mean;
      s2 += e * e;
    }
    double sd = std::sqrt(s2 / std::max<size_t>(1, rows.size()));
    if (!(sd > 1e-12 * (std::fabs(mean) + 1e-300))) sd = 1.0;  // constant feature
    m.mean.push_back(static_cast<float>(mean));
    m.scale.push_back(static_cast<float>(sd));
  }
  // Standardize with the float parameters the online classifier will use.
  std::vector<std::vector<double>> z(rows.size(), std::vector<double>(nf));
  std::vector<int> y(rows.size());
  std::vector<int> present(k, 0);
  for (size_t i = 0; i < rows.size(); ++i) {
    const Window& w = d.windows[rows[i]];
    y[i] = w.label;
    ++present[w.label];
    for (int fi = 0; fi < nf; ++fi)
      z[i][fi] = (w.features[features[fi]] - m.mean[fi]) / m.scale[fi];
  }
  for (int a = 0; a < k; ++a)
    for (int b = a + 1; b < k; ++b) {
      std::vector<float> w;
      float bias = 0;
      if (present[a] && present[b]) {
        train_pair(z, y, a, b, opt, w, bias);
      } else {
        w.assign(nf, 0.f);
        bias = present[a] ? 1.f : -1.f;  // the absent class never wins this pair
      }
      m.weights.insert(m.weights.end(), w.begin(), w.end());
      m.bias.push_back(bias);
    }
  return m;
}

void Confusion::add(const Confusion& o) {
  for (size_t i = 0; i < m_.size(); ++i) m_[i] += o.m_[i];
}
int64_t Confusion::total() const { return std::accumulate(m_.begin(), m_.end(), int64_t{0}); }
double Confusion::accuracy() const {
  int64_t ok = 0;
  for (int c = 0; c < k_; ++c) ok += at(c, c);
  const int64_t t = total();
  return t ? static_cast<double>(ok) / t : 0.0;
}
double Confusion::precision(int c) const {
  int64_t col = 0;
  for (int t = 0; t < k_; ++t) col += at(t, c);
  return col ? static_cast<double>(at(c, c)) / col : 0.0;
}
double Confusion::recall(int c) const {
  int64_t row = 0;
  for (int p = 0; p < k_; ++p) row += at(c, p);
  return row ? static_cast<double>(at(c, c)) / row : 0.0;
}
double Confusion::f1(int c) const {
  const double p = precision(c), r = recall(c);
  return p + r > 0 ? 2 * p * r / (p + r) : 0.0;
}
double Confusion::macro_f1() const {
  double s = 0;
  for (int c = 0; c < k_; ++c) s += f1(c);
  return k_ ? s / k_ : 0.0;
}

std::vector<int> window_folds(const Dataset& d, int k, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<int> fold(d.windows.size(), 0);
  const int nc = static_cast<int>(d.class_names.size());
  int offset = 0;
  for (int c = 0; c < nc; ++c) {
    std::vector<int> idx;
    for (size_t i = 0; i < d.windows.size(); ++i)
      if (d.windows[i].label == c) idx.push_back(static_cast<int>(i));
    std::shuffle(idx.begin(), idx.end(), rng);
    for (size_t j = 0; j < idx.size(); ++j) fold[idx[j]] = static_cast<int>((j + offset) % k);
    offset += static_cast<int>(idx.size());
  }
  return fold;
}

std::vector<int> grouped_folds(const Dataset& d, int k, uint64_t seed) {
  std::mt19937_64 rng(seed);
  const int nr = static_cast<int>(d.run_names.size()), nc = static_cast<int>(d.class_names.size());
  // A run's class: its majority label.
  std::vector<std::vector<int>> counts(nr, std::vector<int>(nc, 0));
  for (const Window& w : d.windows) ++counts[w.run][w.label];
  std::vector<int> run_fold(nr, 0);
  int next = 0;
  for (int c = 0; c < nc; ++c) {
    std::vector<int> runs;
    for (int r = 0; r < nr; ++r) {
      const int major = static_cast<int>(std::max_element(counts[r].begin(), counts[r].end()) -
                                         counts[r].begin());
      if (major == c && counts[r][c] > 0) runs.push_back(r);
    }
    std::shuffle(runs.begin(), runs.end(), rng);
    for (int r : runs) run_fold[r] = next++ % k;
  }
  std::vector<int> fold(d.windows.size());
  for (size_t i = 0; i < d.windows.size(); ++i) fold[i] = run_fold[d.windows[i].run];
  return fold;
}

std::vector<int> block_folds(const Dataset& d, int k, uint64_t seed, double block_s) {
  std::mt19937_64 rng(seed);
  const int nr = static_cast<int>(d.run_names.size());
  std::vector<int64_t> run_t0(nr, INT64_MAX);
  for (const Window& w : d.windows) run_t0[w.run] = std::min(run_t0[w.run], w.start_us);
  const int64_t block_us = static_cast<int64_t>(std::llround(block_s * 1e6));
  // Block key (run, index) -> fold; blocks dealt per class (majority label of the block).
  std::map<std::pair<int, int64_t>, std::vector<int>> blocks;
  for (size_t i = 0; i < d.windows.size(); ++i) {
    const Window& w = d.windows[i];
    blocks[{w.run, (w.start_us - run_t0[w.run]) / block_us}].push_back(static_cast<int>(i));
  }
  const int nc = static_cast<int>(d.class_names.size());
  std::vector<std::vector<const std::vector<int>*>> per_class(nc);
  for (const auto& [key, idx] : blocks) {
    std::vector<int> count(nc, 0);
    for (int i : idx) ++count[d.windows[i].label];
    per_class[std::max_element(count.begin(), count.end()) - count.begin()].push_back(&idx);
  }
  std::vector<int> fold(d.windows.size(), 0);
  int next = 0;
  for (auto& list : per_class) {
    std::shuffle(list.begin(), list.end(), rng);
    for (const std::vector<int>* idx : list) {
      for (int i : *idx) fold[i] = next % k;
      ++next;
    }
  }
  return fold;
}

const char* protocol_name(Protocol p) {
  switch (p) {
    case Protocol::kWindows:
      return "windows";
    case Protocol::kBlocks:
      return "blocks";
    case Protocol::kRuns:
      return "runs";
  }
  return "?";
}

std::vector<int> protocol_folds(const Dataset& d, Protocol p, int k, uint64_t seed) {
  if (p == Protocol::kRuns) return grouped_folds(d, k, seed);
  if (p == Protocol::kBlocks) return block_folds(d, k, seed);
  return window_folds(d, k, seed);
}

void split_fold(const Dataset& d, const std::vector<int>& fold, int f, Protocol p,
                const std::vector<int>& rows, std::vector<int>& train, std::vector<int>& test) {
  train.clear();
  test.clear();
  const size_t n = rows.empty() ? d.windows.size() : rows.size();
  std::vector<int> cand;
  for (size_t j = 0; j < n; ++j) {
    const int i = rows.empty() ? static_cast<int>(j) : rows[j];
    (fold[i] == f ? test : cand).push_back(i);
  }
  if (p != Protocol::kBlocks) {
    train = cand;
    return;
  }
  // Purge: per run, the test windows' time intervals, sorted; drop overlapping training windows.
  std::map<int, std::vector<std::pair<int64_t, int64_t>>> spans;
  for (int i : test)
    spans[d.windows[i].run].push_back({d.windows[i].start_us, d.windows[i].end_us});
  for (auto& [r, v] : spans) std::sort(v.begin(), v.end());
  for (int i : cand) {
    const Window& w = d.windows[i];
    const auto it = spans.find(w.run);
    bool overlap = false;
    if (it != spans.end())
      for (const auto& [s0, s1] : it->second) {
        if (s0 > w.end_us) break;
        if (s1 >= w.start_us) {
          overlap = true;
          break;
        }
      }
    if (!overlap) train.push_back(i);
  }
}

CvResult cross_validate(const Dataset& d, const std::vector<int>& features, int k, int repeats,
                        bool grouped, uint64_t seed, const TrainOptions& opt) {
  return cross_validate(d, features, k, repeats, grouped ? Protocol::kRuns : Protocol::kWindows,
                        seed, opt);
}

CvResult cross_validate(const Dataset& d, const std::vector<int>& features, int k, int repeats,
                        Protocol protocol, uint64_t seed, const TrainOptions& opt,
                        const std::vector<int>& rows) {
  const int nc = static_cast<int>(d.class_names.size());
  CvResult res;
  res.confusion = Confusion(nc);
  res.predicted.assign(d.windows.size(), -1);
  double train_ms = 0, test_us = 0;
  int64_t tested = 0;
  int models = 0;
  std::vector<int> train_rows, test_rows;
  for (int rep = 0; rep < repeats; ++rep) {
    const std::vector<int> fold = protocol_folds(d, protocol, k, seed + rep);
    Confusion conf(nc);
    for (int f = 0; f < k; ++f) {
      split_fold(d, fold, f, protocol, rows, train_rows, test_rows);
      if (test_rows.empty() || train_rows.empty()) continue;
      auto t0 = std::chrono::steady_clock::now();
      const Model m = train_model(d, train_rows, features, opt);
      train_ms += ms_since(t0);
      ++models;
      res.model_bytes = std::max(res.model_bytes, m.byte_size());
      const Classifier clf(m, HUGE_VAL);  // offline evaluation: no out-of-range gating
      Classification out;
      t0 = std::chrono::steady_clock::now();
      for (int r : test_rows) {
        clf.classify(d.windows[r].features.data(), out);
        conf.add(d.windows[r].label, out.class_id);
        if (rep == 0) res.predicted[r] = out.class_id;
      }
      test_us += ms_since(t0) * 1e3;
      tested += static_cast<int64_t>(test_rows.size());
    }
    res.accuracy_mean += conf.accuracy() / repeats;
    res.macro_f1_mean += conf.macro_f1() / repeats;
    res.confusion.add(conf);
  }
  res.train_ms = models ? train_ms / models : 0;
  res.test_us_per_window = tested ? test_us / tested : 0;
  return res;
}

namespace {
// The windows of rows (all if empty).
std::vector<const Window*> row_windows(const Dataset& d, const std::vector<int>& rows) {
  std::vector<const Window*> v;
  if (rows.empty()) {
    for (const Window& w : d.windows) v.push_back(&w);
  } else {
    for (int r : rows) v.push_back(&d.windows[r]);
  }
  return v;
}
}  // namespace

std::vector<double> pc_index(const Dataset& d, const std::vector<int>& features,
                             const std::vector<int>& rows) {
  const std::vector<const Window*> ws = row_windows(d, rows);
  const int nc = static_cast<int>(d.class_names.size());
  std::vector<double> pc(features.size(), 0.0);
  for (size_t fi = 0; fi < features.size(); ++fi) {
    double sum = 0;
    int pairs = 0;
    for (int a = 0; a < nc; ++a)
      for (int b = a + 1; b < nc; ++b) {
        // Eq. 3.23 on the windows of classes a and b, class value 1 (a) or 2 (b).
        double n = 0, sx = 0, sy = 0;
        for (const Window* wp : ws)
          if (wp->label == a || wp->label == b) {
            n += 1;
            sx += wp->features[features[fi]];
            sy += (wp->label == a ? 1.0 : 2.0);
          }
        if (n < 2) continue;
        const double mx = sx / n, my = sy / n;
        double cxy = 0, vx = 0, vy = 0;
        for (const Window* wp : ws)
          if (wp->label == a || wp->label == b) {
            const double ex = wp->features[features[fi]] - mx,
                         ey = (wp->label == a ? 1.0 : 2.0) - my;
            cxy += ex * ey;
            vx += ex * ex;
            vy += ey * ey;
          }
        ++pairs;
        // The class numbering is arbitrary, so the sign is too: |PC| is averaged.
        if (vx > 0 && vy > 0) sum += std::fabs(cxy / std::sqrt(vx * vy));
      }
    pc[fi] = pairs ? sum / pairs : 0.0;  // Eq. 3.24
  }
  return pc;
}

std::vector<double> wb_inverse(const Dataset& d, const std::vector<int>& features,
                               const std::vector<int>& rows) {
  const std::vector<const Window*> ws = row_windows(d, rows);
  const int nc = static_cast<int>(d.class_names.size());
  std::vector<double> out(features.size(), 0.0);
  for (size_t fi = 0; fi < features.size(); ++fi) {
    std::vector<double> s(nc, 0), n(nc, 0);
    double tot = 0;
    for (const Window* wp : ws) {
      s[wp->label] += wp->features[features[fi]];
      n[wp->label] += 1;
      tot += wp->features[features[fi]];
    }
    const double mu = tot / std::max<size_t>(1, ws.size());
    double ssw = 0, ssb = 0;
    int ncl = 0;
    for (int c = 0; c < nc; ++c)
      if (n[c] > 0) {
        ++ncl;
        const double mk = s[c] / n[c];
        ssb += n[c] * (mk - mu) * (mk - mu);  // Eq. 3.27
      }
    for (const Window* wp : ws) {
      const double mk = s[wp->label] / n[wp->label];
      ssw += (wp->features[features[fi]] - mk) * (wp->features[features[fi]] - mk);  // Eq. 3.26
    }
    // WB = m SSW / SSB (Eq. 3.25), score WB^-1; a feature with SSW = 0 separates perfectly.
    out[fi] = ssw > 0 ? ssb / (ncl * ssw) : (ssb > 0 ? 1e300 : 0.0);
  }
  return out;
}

std::vector<int> rank_by(const std::vector<int>& features, const std::vector<double>& score) {
  std::vector<size_t> order(features.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return score[a] > score[b]; });
  std::vector<int> r;
  for (size_t i : order) r.push_back(features[i]);
  return r;
}

SelectionTrace select_features(const Dataset& d, const std::vector<int>& ranking,
                               const SelectionParams& p, const TrainOptions& opt,
                               const Progress& progress, const std::string& tag) {
  SelectionTrace t;
  auto cv_f1 = [&](const std::vector<int>& feats) {
    ++t.evaluated;
    return cross_validate(d, feats, p.folds, p.n_train, false, p.seed, opt).macro_f1_mean;
  };
  const int n0 = std::min<int>(p.n_min - 1, static_cast<int>(ranking.size()));
  t.selected.assign(ranking.begin(), ranking.begin() + n0);
  double best = t.selected.empty() ? 0.0 : cv_f1(t.selected);
  t.f1_history.push_back(best);
  for (size_t i = n0; i < ranking.size(); ++i) {
    std::vector<int> cand = t.selected;
    cand.push_back(ranking[i]);
    const double f1 = cv_f1(cand);
    if (f1 >= p.f1_min && f1 - best >= p.threshold) {
      t.selected = cand;
      best = f1;
      t.f1_history.push_back(f1);
    }
    if (progress && ((i + 1) % 10 == 0 || i + 1 == ranking.size())) {
      char buf[160];
      std::snprintf(buf, sizeof buf,
                    "select %s: %zu/%zu features tried, %zu kept, best macro F1 %.3f", tag.c_str(),
                    i + 1, ranking.size(), t.selected.size(), best);
      progress(buf);
    }
  }
  return t;
}

std::vector<int> union_of(const std::vector<int>& a, const std::vector<int>& b) {
  std::vector<int> u = a;
  for (int f : b)
    if (std::find(u.begin(), u.end(), f) == u.end()) u.push_back(f);
  return u;
}

}  // namespace polibot::terrain

namespace polibot::terrain {
namespace {
std::vector<int> prefix_sizes(int n) {
  std::vector<int> sizes;
  for (int s : {2, 3, 4, 6, 8, 12, 16, 24, 32, 48, 64, 96, 128, 160, 192, 240})
    if (s < n) sizes.push_back(s);
  sizes.push_back(n);
  return sizes;
}

// Bytes of a model with nf features for d's classes (no training needed).
size_t model_bytes_for(const Dataset& d, int nf) {
  Model m;
  m.class_names = d.class_names;
  m.feature_index.assign(nf, static_cast<uint8_t>(kNumMomentFeatures));  // spectral: version 2
  return m.byte_size();
}
}  // namespace

PlateauTrace select_plateau(const Dataset& d, const std::vector<int>& rows,
                            const std::vector<int>& candidates, const PlateauParams& p,
                            const TrainOptions& opt) {
  PlateauTrace t;
  struct Cand {
    std::string ranking;
    std::vector<int> feats;
    double f1;
  };
  std::vector<Cand> all;
  for (const char* name : {"PC", "WB"}) {
    const std::vector<double> score =
        std::string(name) == "PC" ? pc_index(d, candidates, rows) : wb_inverse(d, candidates, rows);
    const std::vector<int> order = rank_by(candidates, score);
    auto& curve = std::string(name) == "PC" ? t.pc_curve : t.wb_curve;
    for (int n : prefix_sizes(static_cast<int>(order.size()))) {
      if (model_bytes_for(d, n) > kMaxModelBytes) break;
      std::vector<int> f(order.begin(), order.begin() + n);
      const double f1 =
          cross_validate(d, f, p.inner_folds, p.inner_repeats, Protocol::kBlocks, p.seed, opt, rows)
              .macro_f1_mean;
      curve.push_back({n, f1});
      all.push_back({name, f, f1});
    }
  }
  if (all.empty()) throw std::runtime_error("select: no candidate set fits the model size limit");
  for (const Cand& c : all) t.best_f1 = std::max(t.best_f1, c.f1);
  const Cand* pick = nullptr;
  for (const Cand& c : all)
    if (c.f1 >= t.best_f1 - p.tolerance &&
        (!pick || c.feats.size() < pick->feats.size() ||
         (c.feats.size() == pick->feats.size() && c.f1 > pick->f1)))
      pick = &c;
  t.selected = pick->feats;
  t.ranking = pick->ranking;
  t.f1 = pick->f1;
  return t;
}

CvResult nested_cross_validate(const Dataset& d, const std::vector<int>& candidates, int k,
                               int repeats, Protocol protocol, uint64_t seed,
                               const PlateauParams& p, const TrainOptions& opt,
                               std::vector<size_t>* selected_sizes) {
  const int nc = static_cast<int>(d.class_names.size());
  CvResult res;
  res.confusion = Confusion(nc);
  res.predicted.assign(d.windows.size(), -1);
  std::vector<int> train_rows, test_rows;
  for (int rep = 0; rep < repeats; ++rep) {
    const std::vector<int> fold = protocol_folds(d, protocol, k, seed + rep);
    Confusion conf(nc);
    for (int f = 0; f < k; ++f) {
      split_fold(d, fold, f, protocol, {}, train_rows, test_rows);
      if (test_rows.empty() || train_rows.empty()) continue;
      const PlateauTrace sel = select_plateau(d, train_rows, candidates, p, opt);
      if (selected_sizes) selected_sizes->push_back(sel.selected.size());
      const Model m = train_model(d, train_rows, sel.selected, opt);
      res.model_bytes = std::max(res.model_bytes, m.byte_size());
      const Classifier clf(m, HUGE_VAL);
      Classification out;
      for (int r : test_rows) {
        clf.classify(d.windows[r].features.data(), out);
        conf.add(d.windows[r].label, out.class_id);
        if (rep == 0) res.predicted[r] = out.class_id;
      }
    }
    res.accuracy_mean += conf.accuracy() / repeats;
    res.macro_f1_mean += conf.macro_f1() / repeats;
    res.confusion.add(conf);
  }
  return res;
}

FilterResult evaluate_filter(const Dataset& d, const std::vector<int>& predicted,
                             const TerrainFilterConfig& config, bool stitched, uint64_t seed) {
  const int nc = static_cast<int>(d.class_names.size());
  FilterResult r{Confusion(nc), Confusion(nc), 0};
  std::vector<std::vector<int>> runs(d.run_names.size());
  for (size_t i = 0; i < d.windows.size(); ++i)
    if (predicted[i] >= 0) runs[d.windows[i].run].push_back(static_cast<int>(i));
  for (auto& v : runs)
    std::sort(v.begin(), v.end(),
              [&](int a, int b) { return d.windows[a].end_us < d.windows[b].end_us; });
  std::vector<size_t> order(runs.size());
  std::iota(order.begin(), order.end(), 0);
  if (stitched) {
    std::mt19937_64 rng(seed);
    std::shuffle(order.begin(), order.end(), rng);
  }
  TerrainFilter filter(nc, config);
  int last_label = -1;
  for (size_t ri : order) {
    if (!stitched) filter.reset();
    for (int i : runs[ri]) {
      const int label = d.windows[i].label;
      if (last_label >= 0 && label != last_label) ++r.switches;
      last_label = label;
      r.raw.add(label, predicted[i]);
      const int fc = filter.update(predicted[i]);
      r.filtered.add(label, fc < 0 ? predicted[i] : fc);
    }
    if (!stitched) last_label = -1;
  }
  return r;
}

}  // namespace polibot::terrain
