// polibot-terrain: offline terrain learning (thesis Sections 3.1.3 and 4.1) on simulator logs and
// CSV datasets, with the onboard feature code.
//
//   polibot-terrain dataset  (--csv-dir DIR [--rate HZ] | --can LOG --lcm LOG [--speed S] |
//   --manifest F) --out DATASET.csv polibot-terrain rank     --data D [--json F] polibot-terrain
//   select   --data D [--n-train N] [--json F] polibot-terrain train    --data D --out MODEL.pbtm
//   [--features best|full|direct|S1M1,...] [--n-train N] polibot-terrain eval     --data D --json F
//   [--repeats R] [--n-train N] [--png-prefix P] polibot-terrain extrapolate --data D --train-speed
//   A --test-speed B [--features best|full|direct] [--json F]
// D is a dataset CSV written by `dataset`, a CSV dataset directory (vulpi layout) or a manifest
// of simulator runs (lines "candump.log truth.lcm speed_m_s"). Common options: --params FILE
// (polibot-proprio parameters: window, hop, vehicle constants; default the onboard file),
// --seed S (default 1), --signals S14,S15,... (restrict the feature sets to these signals, e.g. the
// load- and speed-normalised ones for speed extrapolation). Progress goes to stderr.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <numeric>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "csv_loader.hpp"
#include "polibot/core/resources.hpp"
#include "polibot/proprio/proprio_node.hpp"
#include "terrain_dataset.hpp"
#include "terrain_learning.hpp"

namespace fs = std::filesystem;
using namespace polibot::terrain;
using namespace polibot::proprio;

namespace {

struct Args {
  std::string command;
  std::map<std::string, std::vector<std::string>> opts;
  std::set<std::string> used;
  bool has(const std::string& k) const { return opts.count(k) > 0; }
  std::string get(const std::string& k, const std::string& def = "") {
    used.insert(k);
    return opts.count(k) ? opts[k].back() : def;
  }
  std::string need(const std::string& k) {
    if (!has(k)) throw std::runtime_error(command + ": missing --" + k);
    return get(k);
  }
  std::vector<std::string> all(const std::string& k) {
    used.insert(k);
    return opts.count(k) ? opts[k] : std::vector<std::string>{};
  }
  double num(const std::string& k, double def) {
    const std::string v = get(k);
    if (v.empty()) return def;
    char* end = nullptr;
    const double x = std::strtod(v.c_str(), &end);
    if (*end) throw std::runtime_error("--" + k + ": not a number: " + v);
    return x;
  }
  void finish() const {
    for (const auto& [k, v] : opts)
      if (!used.count(k)) throw std::runtime_error(command + ": unknown option --" + k);
  }
};

void progress(const std::string& s) { std::fprintf(stderr, "[polibot-terrain] %s\n", s.c_str()); }

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

ProprioConfig load_config(Args& a) {
  return load_proprio_params(a.get("params", polibot::core::find_config("proprio.yaml")));
}

// --signals S14,S15,...: restrict every feature set (direct/full/best) to these signals.
void restrict_signals(Args& a, Dataset& d) {
  const std::string list = a.get("signals");
  if (list.empty()) return;
  uint32_t mask = 0;
  std::stringstream ss(list);
  std::string id;
  while (std::getline(ss, id, ',')) {
    int found = -1;
    for (int i = 0; i < kNumSignals; ++i)
      if (id == signal_info(i).id) found = i;
    if (found < 0) throw std::runtime_error("--signals: unknown signal " + id + " (S1..S20)");
    if (!(d.signal_mask & (1u << found)))
      throw std::runtime_error("--signals: " + id + " is not in the dataset");
    mask |= 1u << found;
  }
  d.signal_mask = mask;
}

Dataset load_data_raw(Args& a, const std::string& key);
Dataset load_data(Args& a, const std::string& key) {
  Dataset d = load_data_raw(a, key);
  restrict_signals(a, d);
  return d;
}

Dataset load_data_raw(Args& a, const std::string& key) {
  const std::string path = a.need(key);
  const ProprioConfig cfg = load_config(a);
  const double rate = a.num("rate", 0.0);  // CSV: 0 = the highest input rate
  if (fs::is_directory(path)) return dataset_from_csv_dir(path, cfg, rate, progress);
  std::ifstream in(path);
  std::string first;
  std::getline(in, first);
  if (first.rfind("# polibot-terrain dataset", 0) == 0) return Dataset::load_csv(path);
  // else: a manifest of simulator runs
  Dataset d;
  const std::vector<SimRun> runs = read_manifest(path);
  for (size_t i = 0; i < runs.size(); ++i) {
    d.append(dataset_from_sim_run(runs[i], cfg));
    progress("dataset: run " + std::to_string(i + 1) + "/" + std::to_string(runs.size()) + " " +
             runs[i].name + ", " + std::to_string(d.windows.size()) + " windows so far");
  }
  return d;
}

std::string fname(int f) {
  char n[8];
  feature_name(f, n);
  return n;
}

std::string json_str(const std::string& s) {
  std::string o = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') o += '\\';
    o += c;
  }
  return o + "\"";
}

std::string json_num(double v) {
  if (!std::isfinite(v)) return "null";
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

std::string json_features(const std::vector<int>& f) {
  std::string s = "[";
  for (size_t i = 0; i < f.size(); ++i) s += (i ? "," : "") + json_str(fname(f[i]));
  return s + "]";
}

std::string json_confusion(const Confusion& c) {
  std::string s = "[";
  for (int t = 0; t < c.k(); ++t) {
    s += t ? ",[" : "[";
    for (int p = 0; p < c.k(); ++p) s += (p ? "," : "") + std::to_string(c.at(t, p));
    s += "]";
  }
  return s + "]";
}

std::string json_per_class(const Confusion& c, const std::vector<std::string>& names) {
  std::string s = "{";
  for (int k = 0; k < c.k(); ++k)
    s += (k ? "," : "") + json_str(names[k]) + ":{\"precision\":" + json_num(c.precision(k)) +
         ",\"recall\":" + json_num(c.recall(k)) + ",\"f1\":" + json_num(c.f1(k)) + "}";
  return s + "}";
}

void write_confusion_png(const Confusion& c, const std::vector<std::string>& names,
                         const std::string& title, const std::string& path) {
  const int cell = 90, left = 170, top = 110, k = c.k();
  cv::Mat img(top + k * cell + 20, left + k * cell + 20, CV_8UC3, cv::Scalar(255, 255, 255));
  cv::putText(img, title, {10, 25}, cv::FONT_HERSHEY_SIMPLEX, 0.55, {0, 0, 0}, 1, cv::LINE_AA);
  cv::putText(img, "rows: true class, columns: predicted (count, row %)", {10, 50},
              cv::FONT_HERSHEY_SIMPLEX, 0.45, {60, 60, 60}, 1, cv::LINE_AA);
  for (int t = 0; t < k; ++t) {
    int64_t row = 0;
    for (int p = 0; p < k; ++p) row += c.at(t, p);
    cv::putText(img, names[t].substr(0, 14), {8, top + t * cell + cell / 2 + 5},
                cv::FONT_HERSHEY_SIMPLEX, 0.5, {0, 0, 0}, 1, cv::LINE_AA);
    for (int p = 0; p < k; ++p) {
      const double frac = row ? static_cast<double>(c.at(t, p)) / row : 0.0;
      const int shade = static_cast<int>(255 - 200 * frac);
      const cv::Rect r(left + p * cell, top + t * cell, cell - 2, cell - 2);
      cv::rectangle(img, r, t == p ? cv::Scalar(shade, 255, shade) : cv::Scalar(shade, shade, 255),
                    cv::FILLED);
      char b[32];
      std::snprintf(b, sizeof b, "%lld", static_cast<long long>(c.at(t, p)));
      cv::putText(img, b, {r.x + 10, r.y + 35}, cv::FONT_HERSHEY_SIMPLEX, 0.6, {0, 0, 0}, 1,
                  cv::LINE_AA);
      std::snprintf(b, sizeof b, "%.1f%%", 100 * frac);
      cv::putText(img, b, {r.x + 10, r.y + 65}, cv::FONT_HERSHEY_SIMPLEX, 0.5, {0, 0, 0}, 1,
                  cv::LINE_AA);
    }
  }
  for (int p = 0; p < k; ++p)
    cv::putText(img, names[p].substr(0, 10), {left + p * cell + 4, top - 10},
                cv::FONT_HERSHEY_SIMPLEX, 0.45, {0, 0, 0}, 1, cv::LINE_AA);
  if (!cv::imwrite(path, img)) throw std::runtime_error(path + ": cannot write PNG");
}

std::vector<int> direct_features(const Dataset& d) {
  std::vector<int> f;
  for (int i : d.available_features())
    if (!is_spectral_feature(i) && feature_signal(i) <= kGyroZ) f.push_back(i);  // S1..S11
  return f;
}

// The thesis' feature space: the 4 moments of every available signal.
std::vector<int> moment_features(const Dataset& d) {
  std::vector<int> f;
  for (int i : d.available_features())
    if (!is_spectral_feature(i)) f.push_back(i);
  return f;
}

struct Selection {
  std::vector<int> pc, wb, best;
  double seconds = 0;
};

Selection run_selection(const Dataset& d, const SelectionParams& sp, const TrainOptions& opt) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<int> feats = moment_features(d);  // Fig. 3.8 ranks the moments
  Selection s;
  s.pc = select_features(d, rank_by(feats, pc_index(d, feats)), sp, opt, progress, "PC").selected;
  s.wb = select_features(d, rank_by(feats, wb_inverse(d, feats)), sp, opt, progress, "WB").selected;
  s.best = union_of(s.pc, s.wb);
  s.seconds = seconds_since(t0);
  return s;
}

SelectionParams selection_params(Args& a) {
  SelectionParams sp;
  sp.n_train = static_cast<int>(a.num("n-train", sp.n_train));
  sp.threshold = a.num("threshold", sp.threshold);
  sp.f1_min = a.num("f1-min", sp.f1_min);
  sp.seed = static_cast<uint64_t>(a.num("seed", 1));
  return sp;
}

PlateauParams plateau_params(Args& a) {
  PlateauParams p;
  p.tolerance = a.num("tolerance", p.tolerance);
  p.inner_folds = static_cast<int>(a.num("inner-folds", p.inner_folds));
  p.seed = static_cast<uint64_t>(a.num("seed", 1));
  return p;
}

std::vector<int> feature_set(Args& a, const Dataset& d, const TrainOptions& opt,
                             const std::string& default_set = "selected") {
  const std::string which = a.get("features", default_set);
  if (which == "full") return moment_features(d);
  if (which == "all") return d.available_features();
  if (which == "direct") return direct_features(d);
  if (which == "best") return run_selection(d, selection_params(a), opt).best;
  if (which == "selected")
    return select_plateau(d, {}, d.available_features(), plateau_params(a), opt).selected;
  std::vector<int> f;
  std::stringstream ss(which);
  std::string n;
  while (std::getline(ss, n, ',')) {
    const int i = parse_feature_name(n.c_str());
    if (i < 0) throw std::runtime_error("--features: bad feature name " + n);
    if (!(d.signal_mask & (1u << feature_signal(i))))
      throw std::runtime_error("--features: " + n + " uses a signal the dataset does not have");
    f.push_back(i);
  }
  return f;
}

void write_file(const std::string& path, const std::string& text) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error(path + ": cannot write");
  out << text;
}

std::string dataset_summary_json(const Dataset& d) {
  std::string s = "\"n_windows\":" + std::to_string(d.windows.size()) + ",\"classes\":[";
  for (size_t i = 0; i < d.class_names.size(); ++i)
    s += (i ? "," : "") + json_str(d.class_names[i]);
  s += "],\"n_runs\":" + std::to_string(d.run_names.size()) + ",\"signals\":[";
  bool first = true;
  for (int i = 0; i < kNumSignals; ++i)
    if (d.signal_mask & (1u << i)) {
      s += (first ? "" : ",") + json_str(signal_info(i).id);
      first = false;
    }
  s += "],\"window_s\":" + json_num(d.window_samples / d.rate_hz) +
       ",\"hop_s\":" + json_num(d.hop_samples / d.rate_hz) + ",\"rate_hz\":" + json_num(d.rate_hz);
  s += ",\"windows_dropped\":{";
  bool first_k = true;
  for (const auto& [k, v] : d.windows_dropped) {
    s += (first_k ? "" : ",") + json_str(k) + ":" + std::to_string(v);
    first_k = false;
  }
  s += "},\"input_rate_hz\":{";
  first_k = true;
  for (const auto& [k, r] : d.input_rate_hz) {
    s += (first_k ? "" : ",") + json_str(k) + ":[" + json_num(r.first) + "," + json_num(r.second) +
         "]";
    first_k = false;
  }
  s += "},\"warnings\":[";
  for (size_t i = 0; i < d.warnings.size(); ++i) s += (i ? "," : "") + json_str(d.warnings[i]);
  return s + "]";
}

// windows_dropped by reason and input rates, on the console.
void print_dropped(const Dataset& d) {
  std::printf("windows kept %zu, dropped %lld", d.windows.size(),
              static_cast<long long>(d.dropped_total()));
  if (!d.windows_dropped.empty()) {
    std::printf(":");
    for (const auto& [k, v] : d.windows_dropped)
      std::printf(" %s %lld", k.c_str(), static_cast<long long>(v));
  }
  std::printf("\n");
  for (const auto& [k, r] : d.input_rate_hz)
    std::printf("input %s: %.4g..%.4g Hz, resampled to %.4g Hz\n", k.c_str(), r.first, r.second,
                d.rate_hz);
  if (!d.warnings.empty())
    std::printf("%zu loader warnings (see stderr / JSON)\n", d.warnings.size());
}

int cmd_dataset(Args& a) {
  const std::string out = a.need("out");
  Dataset d;
  if (a.has("csv-dir")) {
    a.opts["data"] = {a.get("csv-dir")};
    d = load_data(a, "data");
  } else if (a.has("manifest")) {
    a.opts["data"] = {a.get("manifest")};
    d = load_data(a, "data");
  } else {
    const std::vector<std::string> cans = a.all("can"), lcms = a.all("lcm"),
                                   speeds = a.all("speed");
    if (cans.empty() || cans.size() != lcms.size())
      throw std::runtime_error("dataset: give --csv-dir, --manifest, or --can/--lcm pairs");
    const ProprioConfig cfg = load_config(a);
    for (size_t i = 0; i < cans.size(); ++i) {
      SimRun r;
      r.candump_path = cans[i];
      r.lcm_path = lcms[i];
      r.speed_m_s = i < speeds.size() ? std::stod(speeds[i]) : NAN;
      r.name = fs::path(cans[i]).stem().string();
      d.append(dataset_from_sim_run(r, cfg));
      progress("dataset: " + r.name + ": " + std::to_string(d.windows.size()) + " windows so far");
    }
  }
  a.get("rate");
  a.get("params");
  a.finish();
  d.save_csv(out);
  std::printf("dataset: %zu windows, %zu classes, %zu runs at %.4g Hz -> %s\n", d.windows.size(),
              d.class_names.size(), d.run_names.size(), d.rate_hz, out.c_str());
  print_dropped(d);
  return 0;
}

int cmd_rank(Args& a) {
  const Dataset d = load_data(a, "data");
  const std::string json = a.get("json");
  a.finish();
  const std::vector<int> feats = d.available_features();
  const std::vector<double> pc = pc_index(d, feats), wb = wb_inverse(d, feats);
  double wbmax = 0;
  for (double v : wb) wbmax = std::max(wbmax, v);
  const std::vector<int> order = rank_by(feats, wb);
  std::printf("%-7s %-8s %-8s %10s %8s\n", "feature", "signal", "moment", "WB^-1/max", "PC");
  static const char* const kMoment[4] = {"mean", "std", "skewness", "kurtosis"};
  static const char* const kSpectral[kNumSpectral] = {"band1", "band2",    "band3",   "band4",
                                                      "band5", "centroid", "rolloff", "zcr"};
  auto kind = [&](int f) {
    return is_spectral_feature(f) ? kSpectral[(f - kNumMomentFeatures) % kNumSpectral]
                                  : kMoment[f % kNumMoments];
  };
  std::string js = "{" + dataset_summary_json(d) + ",\"ranking\":[";
  for (size_t r = 0; r < order.size(); ++r) {
    const size_t i = std::find(feats.begin(), feats.end(), order[r]) - feats.begin();
    std::printf("%-7s %-8s %-8s %10.3f %8.3f\n", fname(order[r]).c_str(),
                signal_info(feature_signal(order[r])).symbol, kind(order[r]),
                wbmax > 0 ? wb[i] / wbmax : 0, pc[i]);
    js += (r ? "," : "") + std::string("{\"feature\":") + json_str(fname(order[r])) +
          ",\"wb_inv_norm\":" + json_num(wbmax > 0 ? wb[i] / wbmax : 0) +
          ",\"pc\":" + json_num(pc[i]) + "}";
  }
  js += "]}\n";
  if (!json.empty()) write_file(json, js);
  return 0;
}

int cmd_select(Args& a) {
  const Dataset d = load_data(a, "data");
  const SelectionParams sp = selection_params(a);
  const std::string json = a.get("json");
  a.finish();
  const Selection s = run_selection(d, sp, TrainOptions{});
  auto names = [](const std::vector<int>& f) {
    std::string o;
    for (int i : f) o += fname(i) + " ";
    return o;
  };
  std::printf("PC set (%zu): %s\nWB set (%zu): %s\nunion = best (%zu): %s\n", s.pc.size(),
              names(s.pc).c_str(), s.wb.size(), names(s.wb).c_str(), s.best.size(),
              names(s.best).c_str());
  if (!json.empty())
    write_file(json, "{\"pc\":" + json_features(s.pc) + ",\"wb\":" + json_features(s.wb) +
                         ",\"best\":" + json_features(s.best) +
                         ",\"seconds\":" + json_num(s.seconds) + "}\n");
  return 0;
}

int cmd_train(Args& a) {
  const Dataset d = load_data(a, "data");
  const std::string out = a.need("out");
  const TrainOptions opt;
  const std::vector<int> feats = feature_set(a, d, opt);
  a.get("n-train");
  a.get("threshold");
  a.get("f1-min");
  a.get("seed");
  a.get("tolerance");
  a.get("inner-folds");
  a.finish();
  std::vector<int> rows(d.windows.size());
  for (size_t i = 0; i < rows.size(); ++i) rows[i] = static_cast<int>(i);
  const auto t0 = std::chrono::steady_clock::now();
  const Model m = train_model(d, rows, feats, opt);
  const double ms = seconds_since(t0) * 1e3;
  m.save(out);
  std::printf("train: %zu windows, %d classes, %d features (%s), %.1f ms -> %s (%zu B)\n",
              d.windows.size(), m.n_classes(), m.n_features(), json_features(feats).c_str(), ms,
              out.c_str(), m.serialize().size());
  return 0;
}

constexpr Protocol kProtocols[3] = {Protocol::kWindows, Protocol::kBlocks, Protocol::kRuns};
const char* protocol_title(Protocol p) {
  switch (p) {
    case Protocol::kWindows:
      return "5-fold CV over random windows";
    case Protocol::kBlocks:
      return "5-fold CV over contiguous 5 s blocks";
    case Protocol::kRuns:
      return "5-fold CV grouped by run";
  }
  return "";
}

struct SetEval {
  std::string name;
  std::vector<int> feats;
  CvResult cv[3];  // kProtocols order
  size_t bytes = 0;
  double train_all_ms = 0;
};

// Per-protocol figures: {"windows":{accuracy, macro_f1, per_class, confusion}, ...}, plus the
// legacy keys accuracy (windows) and accuracy_grouped (runs).
std::string protocols_json(const SetEval& e, const Dataset& d) {
  std::string s = "\"accuracy\":" + json_num(e.cv[0].accuracy_mean) +
                  ",\"accuracy_block\":" + json_num(e.cv[1].accuracy_mean) +
                  ",\"accuracy_grouped\":" + json_num(e.cv[2].accuracy_mean) +
                  ",\"macro_f1\":" + json_num(e.cv[0].confusion.macro_f1()) +
                  ",\"macro_f1_block\":" + json_num(e.cv[1].confusion.macro_f1()) +
                  ",\"macro_f1_grouped\":" + json_num(e.cv[2].confusion.macro_f1()) +
                  ",\"per_class\":" + json_per_class(e.cv[0].confusion, d.class_names) +
                  ",\"protocols\":{";
  for (int p = 0; p < 3; ++p)
    s += std::string(p ? "," : "") + json_str(protocol_name(kProtocols[p])) +
         ":{\"accuracy\":" + json_num(e.cv[p].accuracy_mean) +
         ",\"macro_f1\":" + json_num(e.cv[p].confusion.macro_f1()) +
         ",\"per_class\":" + json_per_class(e.cv[p].confusion, d.class_names) +
         ",\"confusion\":" + json_confusion(e.cv[p].confusion) + "}";
  return s + "}";
}

std::string set_json(const SetEval& e, const Dataset& d, const std::string& png_prefix) {
  for (int p = 0; p < 3; ++p)
    write_confusion_png(e.cv[p].confusion, d.class_names,
                        e.name + " set, " + protocol_title(kProtocols[p]),
                        png_prefix + "_" + e.name + "_" + protocol_name(kProtocols[p]) + ".png");
  return json_str(e.name) + ":{" + protocols_json(e, d) +
         ",\"n_windows\":" + std::to_string(d.windows.size()) +
         ",\"n_features_selected\":" + std::to_string(e.feats.size()) +
         ",\"model_bytes\":" + std::to_string(e.bytes) +
         ",\"fits_model_limit\":" + (e.bytes <= kMaxModelBytes ? "true" : "false") +
         ",\"features\":" + json_features(e.feats) +
         ",\"training_ms_per_model\":" + json_num(e.cv[0].train_ms) +
         ",\"training_ms_all_windows\":" + json_num(e.train_all_ms) +
         ",\"testing_us_per_window\":" + json_num(e.cv[0].test_us_per_window) + "}";
}

SetEval evaluate_set(const Dataset& d, const std::string& name, const std::vector<int>& feats,
                     int repeats, uint64_t seed, const TrainOptions& opt) {
  SetEval e;
  e.name = name;
  e.feats = feats;
  progress("eval: " + name + " set (" + std::to_string(feats.size()) +
           " features): " + std::to_string(repeats) + " x 5-fold, windows / blocks / runs");
  for (int p = 0; p < 3; ++p)
    e.cv[p] = cross_validate(d, feats, 5, repeats, kProtocols[p], seed, opt);
  std::vector<int> rows(d.windows.size());
  std::iota(rows.begin(), rows.end(), 0);
  const auto t0 = std::chrono::steady_clock::now();
  e.bytes = train_model(d, rows, feats, opt).byte_size();
  e.train_all_ms = seconds_since(t0) * 1e3;
  return e;
}

void print_table(const std::vector<SetEval>& table, const SetEval& shipped) {
  std::printf("\n%-38s", "linear SVM, feature set");
  for (const SetEval& r : table) std::printf(" %9s", r.name.c_str());
  std::printf(" %9s\n%-38s", "SHIPPED*", "features");
  for (const SetEval& r : table) std::printf(" %9zu", r.feats.size());
  std::printf(" %9zu", shipped.feats.size());
  for (int p = 0; p < 3; ++p) {
    std::printf("\n%-38s", (std::string("accuracy [%], ") + protocol_name(kProtocols[p])).c_str());
    for (const SetEval& r : table) std::printf(" %9.1f", 100 * r.cv[p].accuracy_mean);
    std::printf(" %9.1f", 100 * shipped.cv[p].accuracy_mean);
  }
  for (int p = 0; p < 3; ++p) {
    std::printf("\n%-38s", (std::string("macro F1, ") + protocol_name(kProtocols[p])).c_str());
    for (const SetEval& r : table) std::printf(" %9.3f", r.cv[p].confusion.macro_f1());
    std::printf(" %9.3f", shipped.cv[p].confusion.macro_f1());
  }
  std::printf("\n%-38s", "model file [B] (limit 4096)");
  for (const SetEval& r : table) std::printf(" %9zu", r.bytes);
  std::printf(" %9zu", shipped.bytes);
  std::printf("\n%-38s", "training time per model [ms]");
  for (const SetEval& r : table) std::printf(" %9.2f", r.cv[0].train_ms);
  std::printf("\n%-38s", "testing time per window [us]");
  for (const SetEval& r : table) std::printf(" %9.3f", r.cv[0].test_us_per_window);
  std::printf("\n* SHIPPED = selection by plateau rule inside each training fold (nested CV)\n");
}

std::string filter_json(const Dataset& d, const CvResult& cv, const TerrainFilterConfig& fc,
                        uint64_t seed, const char* protocol) {
  std::string s;
  for (bool stitched : {false, true}) {
    const FilterResult r = evaluate_filter(d, cv.predicted, fc, stitched, seed);
    std::printf(
        "filter (%s folds, %s): raw %.1f %% -> filtered %.1f %% (macro F1 %.3f -> %.3f, "
        "%lld class switches)\n",
        protocol, stitched ? "runs stitched in random order" : "contiguous runs",
        100 * r.raw.accuracy(), 100 * r.filtered.accuracy(), r.raw.macro_f1(),
        r.filtered.macro_f1(), static_cast<long long>(r.switches));
    s += std::string(s.empty() ? "" : ",") + json_str(stitched ? "stitched" : "per_run") +
         ":{\"raw_accuracy\":" + json_num(r.raw.accuracy()) +
         ",\"filtered_accuracy\":" + json_num(r.filtered.accuracy()) +
         ",\"raw_macro_f1\":" + json_num(r.raw.macro_f1()) +
         ",\"filtered_macro_f1\":" + json_num(r.filtered.macro_f1()) +
         ",\"switches\":" + std::to_string(r.switches) +
         ",\"filtered_confusion\":" + json_confusion(r.filtered) + "}";
  }
  return "{" + s + "}";
}

int cmd_eval(Args& a) {
  const auto t_all = std::chrono::steady_clock::now();
  const Dataset d = load_data(a, "data");
  const ProprioConfig cfg = load_config(a);
  const std::string json = a.need("json");
  const int repeats = static_cast<int>(a.num("repeats", 10));
  const int nested_repeats = static_cast<int>(a.num("nested-repeats", 2));
  const uint64_t seed = static_cast<uint64_t>(a.num("seed", 1));
  std::string png = a.get("png-prefix");
  if (png.empty()) png = (fs::path(json).parent_path() / fs::path(json).stem()).string();
  const SelectionParams sp = selection_params(a);
  const PlateauParams pp = plateau_params(a);
  a.finish();
  const TrainOptions opt;
  progress("eval: " + std::to_string(d.windows.size()) + " windows, " +
           std::to_string(d.class_names.size()) + " classes, " +
           std::to_string(d.run_names.size()) + " runs");
  print_dropped(d);
  const Selection sel = run_selection(d, sp, opt);
  const std::vector<int> all_feats = d.available_features();
  const PlateauTrace ship = select_plateau(d, {}, all_feats, pp, opt);
  const std::vector<std::pair<std::string, std::vector<int>>> sets = {
      {"direct", direct_features(d)},
      {"full", moment_features(d)},
      {"best", sel.best},
      {"all", all_feats},
      {"selected", ship.selected}};
  std::vector<SetEval> table;
  std::string sets_js = "\"sets\":{";
  for (const auto& [name, feats] : sets) {
    if (feats.empty()) {  // e.g. --signals without direct signals: nothing to evaluate
      progress("eval: " + name + " set is empty (no features with --signals), skipped");
      continue;
    }
    table.push_back(evaluate_set(d, name, feats, repeats, seed, opt));
    sets_js += (table.size() > 1 ? "," : "") + set_json(table.back(), d, png);
  }
  // The shipped configuration, measured honestly: selection inside every outer training fold.
  SetEval shipped;
  shipped.name = "shipped_nested";
  shipped.feats = ship.selected;
  std::vector<size_t> sizes;
  for (int p = 0; p < 3; ++p) {
    progress(std::string("eval: nested CV of the selection, ") + protocol_name(kProtocols[p]));
    shipped.cv[p] = nested_cross_validate(d, all_feats, 5, nested_repeats, kProtocols[p], seed, pp,
                                          opt, &sizes);
  }
  std::vector<int> rows(d.windows.size());
  std::iota(rows.begin(), rows.end(), 0);
  shipped.bytes = train_model(d, rows, ship.selected, opt).byte_size();
  set_json(shipped, d, png);  // PNGs of the nested figures
  print_table(table, shipped);
  const std::string filt_b = filter_json(d, shipped.cv[1], cfg.filter, seed, "block");
  const std::string filt_r = filter_json(d, shipped.cv[2], cfg.filter, seed, "run");
  size_t smin = SIZE_MAX, smax = 0;
  for (size_t z : sizes) smin = std::min(smin, z), smax = std::max(smax, z);
  std::string curve = "{\"pc\":[";
  for (size_t i = 0; i < ship.pc_curve.size(); ++i)
    curve += (i ? ",[" : "[") + std::to_string(ship.pc_curve[i].first) + "," +
             json_num(ship.pc_curve[i].second) + "]";
  curve += "],\"wb\":[";
  for (size_t i = 0; i < ship.wb_curve.size(); ++i)
    curve += (i ? ",[" : "[") + std::to_string(ship.wb_curve[i].first) + "," +
             json_num(ship.wb_curve[i].second) + "]";
  curve += "]}";
  std::string js = "{" + dataset_summary_json(d) + ",\"repeats\":" + std::to_string(repeats) +
                   ",\"nested_repeats\":" + std::to_string(nested_repeats) +
                   ",\"seed\":" + std::to_string(seed) + ",\"folds\":5,\"block_s\":5";
  js += ",\"shipped_set\":\"selected\"," + protocols_json(shipped, d) +
        ",\"n_features_selected\":" + std::to_string(ship.selected.size()) +
        ",\"features\":" + json_features(ship.selected) +
        ",\"model_bytes\":" + std::to_string(shipped.bytes);
  js += "," + sets_js + "}";
  js += ",\"selection\":{\"rule\":\"plateau\",\"ranking\":" + json_str(ship.ranking) +
        ",\"tolerance\":" + json_num(pp.tolerance) +
        ",\"inner_folds\":" + std::to_string(pp.inner_folds) +
        ",\"inner_protocol\":\"blocks\",\"inner_macro_f1\":" + json_num(ship.f1) +
        ",\"best_inner_macro_f1\":" + json_num(ship.best_f1) + ",\"curves\":" + curve +
        ",\"nested_sizes\":[" + std::to_string(sizes.empty() ? 0 : smin) + "," +
        std::to_string(smax) + "]" + ",\"fig3_8\":{\"pc\":" + json_features(sel.pc) +
        ",\"wb\":" + json_features(sel.wb) + ",\"union\":" + json_features(sel.best) +
        ",\"n_train\":" + std::to_string(sp.n_train) + ",\"threshold\":" + json_num(sp.threshold) +
        ",\"f1_min\":" + json_num(sp.f1_min) + ",\"seconds\":" + json_num(sel.seconds) + "}}";
  js += ",\"filter\":{\"switch_probability\":" + json_num(cfg.filter.switch_probability) +
        ",\"hit_probability\":" + json_num(cfg.filter.hit_probability) + ",\"blocks\":" + filt_b +
        ",\"runs\":" + filt_r + "}";
  const double windows_total = static_cast<double>(d.windows.size() + d.dropped_total());
  js += ",\"timings\":{\"feature_extraction_us_per_sample\":" +
        json_num(d.samples ? d.extraction_s * 1e6 / d.samples : 0) +
        ",\"feature_extraction_us_per_window\":" +
        json_num(windows_total > 0 ? d.extraction_s * 1e6 / windows_total : 0) +
        ",\"total_s\":" + json_num(seconds_since(t_all)) + "}}\n";
  write_file(json, js);
  std::printf("eval: wrote %s and %s_*.png\n", json.c_str(), png.c_str());
  return 0;
}

int cmd_extrapolate(Args& a) {
  const Dataset d = load_data(a, "data");
  const double train_speed = a.num("train-speed", NAN), test_speed = a.num("test-speed", NAN);
  if (!std::isfinite(train_speed) || !std::isfinite(test_speed))
    throw std::runtime_error("extrapolate: --train-speed and --test-speed are required");
  const std::string json = a.get("json");
  const TrainOptions opt;
  auto match = [](double s, double want) {
    return std::isfinite(s) && std::fabs(s - want) < 1e-6 + 0.01 * std::fabs(want);
  };
  std::vector<int> tr, te;
  for (size_t i = 0; i < d.windows.size(); ++i) {
    const double s = d.run_speed_m_s[d.windows[i].run];
    if (match(s, train_speed)) tr.push_back(static_cast<int>(i));
    if (match(s, test_speed)) te.push_back(static_cast<int>(i));
  }
  if (tr.empty() || te.empty())
    throw std::runtime_error(
        "extrapolate: no windows at the train or test speed (runs need a speed: manifest column 3 "
        "or --speed)");
  // Features selected on the training speed only (the test speed is unseen).
  Dataset dtr = d;
  dtr.windows.clear();
  for (int i : tr) dtr.windows.push_back(d.windows[i]);
  // Default: the thesis' Fig. 3.8 set, as the speed extrapolation of Table 4.3.
  const std::vector<int> feats = feature_set(a, dtr, opt, "best");
  a.get("n-train");
  a.get("threshold");
  a.get("f1-min");
  a.get("seed");
  a.get("tolerance");
  a.get("inner-folds");
  a.finish();
  const Model m = train_model(d, tr, feats, opt);
  const Classifier clf(m, HUGE_VAL);
  Confusion c(static_cast<int>(d.class_names.size()));
  Classification out;
  for (int i : te) {
    clf.classify(d.windows[i].features.data(), out);
    c.add(d.windows[i].label, out.class_id);
  }
  std::printf(
      "extrapolate: train %.3g m/s (%zu windows) -> test %.3g m/s (%zu windows): accuracy %.1f %%, "
      "macro F1 %.3f\n",
      train_speed, tr.size(), test_speed, te.size(), 100 * c.accuracy(), c.macro_f1());
  for (int k = 0; k < c.k(); ++k)
    std::printf("  %-12s P %.3f R %.3f F1 %.3f\n", d.class_names[k].c_str(), c.precision(k),
                c.recall(k), c.f1(k));
  if (!json.empty())
    write_file(json, "{\"train_speed\":" + json_num(train_speed) + ",\"test_speed\":" +
                         json_num(test_speed) + ",\"accuracy\":" + json_num(c.accuracy()) +
                         ",\"macro_f1\":" + json_num(c.macro_f1()) + ",\"per_class\":" +
                         json_per_class(c, d.class_names) + ",\"confusion\":" + json_confusion(c) +
                         ",\"n_features_selected\":" + std::to_string(feats.size()) +
                         ",\"n_train_windows\":" + std::to_string(tr.size()) +
                         ",\"n_test_windows\":" + std::to_string(te.size()) + "}\n");
  return 0;
}

// Replays a candump log through the onboard pipeline (as polibot-proprio would see it) and prints
// one line per window: what the rover "feels".
int cmd_classify(Args& a) {
  ProprioConfig cfg = load_config(a);
  const std::string can_path = a.need("can");
  const std::string model_path = a.get("model", cfg.model_path);
  a.finish();
  cfg.model_path = model_path;
  cfg.require_model = true;
  const std::optional<Model> model = load_configured_model(cfg);
  std::vector<polibot::can::CanFrame> frames;
  {
    std::ifstream in(can_path);
    if (!in) throw std::runtime_error(can_path + ": cannot open candump log");
    std::string line;
    polibot::can::CanFrame f;
    while (std::getline(in, line))
      if (parse_candump_line(line, f)) frames.push_back(f);
  }
  int64_t t0 = frames.empty() ? 0 : frames.front().timestamp_us;
  int n = 0, ok = 0;
  std::map<std::string, int> counts;
  TerrainFilter filter(model->n_classes(), cfg.filter);  // as polibot-proprio publishes it
  replay_frames(frames, cfg, &*model, nullptr, [&](const WindowReport& rep) {
    const Classification& c = rep.result;
    static const char* const kDifficulty[] = {"low", "medium", "high"};
    const std::string name = c.class_id >= 0 ? model->class_names[c.class_id] : "unknown";
    const int fc = filter.update(c.class_id);
    std::printf("%8.2f s  %-10s difficulty %-7s confidence %.2f  filtered %-10s p %.2f  %s\n",
                (rep.end_us - t0) * 1e-6, name.c_str(),
                c.difficulty >= 0 ? kDifficulty[c.difficulty] : "unknown", c.confidence,
                fc >= 0 ? model->class_names[fc].c_str() : "unknown", filter.probability(),
                c.class_id >= 0 ? "" : c.reason_detail);
    ++n;
    ok += c.class_id >= 0;
    ++counts[name];
  });
  std::printf("classify: %d windows, %d classified:", n, ok);
  for (const auto& [k, v] : counts) std::printf(" %s %d", k.c_str(), v);
  std::printf("\n");
  return 0;
}

int usage() {
  std::fprintf(
      stderr,
      "usage: polibot-terrain dataset|rank|select|train|eval|extrapolate [options]\n"
      "  dataset  (--csv-dir DIR [--rate HZ] | --can LOG --lcm LOG [--speed S] ... | "
      "--manifest F) --out DATASET.csv\n"
      "  rank     --data D [--json F]\n"
      "  select   --data D [--n-train N] [--json F]\n"
      "  train    --data D --out MODEL.pbtm [--features selected|best|full|all|direct|S1M1,...]\n"
      "  eval     --data D --json F [--repeats R] [--nested-repeats R] [--n-train N]\n"
      "           [--tolerance F1] [--inner-folds K] [--png-prefix P]\n"
      "  extrapolate --data D --train-speed A --test-speed B [--features ...] [--json F]\n"
      "  classify --can LOG [--model MODEL.pbtm] (replay a candump log through the "
      "onboard pipeline)\n"
      "  common: --params proprio.yaml, --seed S, --rate HZ (CSV datasets, default: highest input\n"
      "          rate),\n"
      "          --signals S14,S15,... (restrict all feature sets to these signals)\n");
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) return usage();
  Args a;
  a.command = argv[1];
  for (int i = 2; i < argc; ++i) {
    std::string k = argv[i];
    if (k.rfind("--", 0) != 0 || i + 1 >= argc) {
      std::fprintf(stderr, "polibot-terrain: expected --option value, got '%s'\n", k.c_str());
      return usage();
    }
    a.opts[k.substr(2)].push_back(argv[++i]);
  }
  try {
    if (a.command == "dataset") return cmd_dataset(a);
    if (a.command == "rank") return cmd_rank(a);
    if (a.command == "select") return cmd_select(a);
    if (a.command == "train") return cmd_train(a);
    if (a.command == "eval") return cmd_eval(a);
    if (a.command == "extrapolate") return cmd_extrapolate(a);
    if (a.command == "classify") return cmd_classify(a);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "polibot-terrain %s: error: %s\n", a.command.c_str(), e.what());
    return 1;
  }
  return usage();
}
