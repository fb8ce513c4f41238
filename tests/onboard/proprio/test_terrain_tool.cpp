// polibot-terrain: indices, folds, training, selection, simulator-log datasets, the online/offline
// identity with polibot-proprio, and the real (vulpi) dataset.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <polibot/terrain_class_t.hpp>
#include <random>
#include <set>

#include "polibot/core/lcm_sinks.hpp"
#include "polibot/msgs/channels.hpp"
#include "polibot/proprio/proprio_node.hpp"
#include "synthetic_rover.hpp"
#include "terrain_dataset.hpp"
#include "terrain_learning.hpp"

namespace fs = std::filesystem;
using namespace polibot;
using namespace polibot::proprio;
using namespace polibot::terrain;
using polibot::proprio::testing::Segment;
using polibot::proprio::testing::synth_drive;

namespace {
const std::string kTool = std::string(POLIBOT_BINARY_DIR) + "/bin/polibot-terrain";
const std::string kParams = POLIBOT_SOURCE_DIR "/onboard/proprio/params/proprio.yaml";

std::string tmp_dir(const std::string& name) {
  const fs::path p = fs::path(POLIBOT_BINARY_DIR) / "test_terrain_tmp" / name;
  fs::remove_all(p);
  fs::create_directories(p);
  return p.string();
}

int run(const std::string& cmd) { return std::system((cmd + " > /dev/null 2>&1").c_str()); }

// Gaussian toy dataset: feature 0 = class * sep + noise, the rest pure noise; runs of 20 windows.
Dataset toy(int classes, int windows_per_class, double sep, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n(0, 1);
  Dataset d;
  for (int c = 0; c < classes; ++c) d.class_names.push_back("c" + std::to_string(c));
  d.signal_mask = (1u << kNumSignals) - 1;
  d.window_samples = 200;
  d.hop_samples = 100;
  d.rate_hz = 100;
  for (int c = 0; c < classes; ++c)
    for (int i = 0; i < windows_per_class; ++i) {
      if (i % 20 == 0) {
        d.run_names.push_back("run" + std::to_string(d.run_names.size()));
        d.run_speed_m_s.push_back(0.1);
      }
      Window w;
      for (double& f : w.features) f = n(rng);
      w.features[0] += c * sep;
      w.features[5] = 3 * n(rng) + 0.5 * c * sep;  // weaker informative feature
      w.label = c;
      w.run = static_cast<int>(d.run_names.size()) - 1;
      d.windows.push_back(w);
    }
  return d;
}

std::vector<int> all_rows(const Dataset& d) {
  std::vector<int> r(d.windows.size());
  for (size_t i = 0; i < r.size(); ++i) r[i] = static_cast<int>(i);
  return r;
}

// Writes a simulator-like run (candump + LCM truth) and returns its paths.
SimRun write_sim_run(const std::string& dir, const std::string& name,
                     const std::vector<Segment>& segs, double speed, uint64_t seed) {
  const auto log = synth_drive(segs, speed, seed);
  SimRun r;
  r.candump_path = dir + "/" + name + ".log";
  r.lcm_path = dir + "/" + name + ".lcm";
  r.speed_m_s = speed;
  r.name = name;
  polibot::proprio::testing::write_candump(log.frames, r.candump_path);
  polibot::proprio::testing::write_truth_log(log.truth, r.lcm_path);
  return r;
}
}  // namespace

TEST(TerrainIndices, PcAndWbPreferTheInformativeFeature) {
  const Dataset d = toy(3, 60, 2.0, 1);
  const std::vector<int> feats = {0, 5, 10, 40};
  const std::vector<double> pc = pc_index(d, feats), wb = wb_inverse(d, feats);
  EXPECT_GT(pc[0], pc[1]);
  EXPECT_GT(pc[1], pc[2]);
  EXPECT_GT(wb[0], wb[1]);
  EXPECT_GT(wb[1], wb[3]);
  EXPECT_EQ(rank_by(feats, wb).front(), 0);
}

TEST(TerrainIndices, WbMatchesEquations3_25To3_27OnAHandExample) {
  Dataset d;
  d.class_names = {"a", "b"};
  d.run_names = {"r"};
  d.run_speed_m_s = {0};
  d.signal_mask = 1;
  for (double v : {1.0, 2.0, 3.0}) {
    Window w;
    w.features[0] = v;
    w.label = 0;
    w.run = 0;
    d.windows.push_back(w);
  }
  for (double v : {5.0, 7.0}) {
    Window w;
    w.features[0] = v;
    w.label = 1;
    w.run = 0;
    d.windows.push_back(w);
  }
  // mu_a = 2, mu_b = 6, mu = 3.6; SSW = 2 + 2 = 4; SSB = 3*1.6^2 + 2*2.4^2 = 19.2; WB = 2*4/19.2.
  EXPECT_NEAR(wb_inverse(d, {0})[0], 19.2 / (2 * 4.0), 1e-12);
  // PC: correlation of {1,2,3,5,7} with {1,1,1,2,2}: cov 4.8, var_x 23.2, var_y 1.2 (sums).
  EXPECT_NEAR(pc_index(d, {0})[0], 4.8 / std::sqrt(23.2 * 1.2), 1e-12);
}

TEST(TerrainFolds, GroupedFoldsNeverSplitARun) {
  const Dataset d = toy(3, 100, 1.0, 2);
  const std::vector<int> fold = grouped_folds(d, 5, 9);
  std::vector<std::set<int>> run_folds(d.run_names.size());
  for (size_t i = 0; i < d.windows.size(); ++i) run_folds[d.windows[i].run].insert(fold[i]);
  for (const auto& s : run_folds) EXPECT_EQ(s.size(), 1u);
  std::set<int> used(fold.begin(), fold.end());
  EXPECT_EQ(used.size(), 5u);
}

TEST(TerrainFolds, WindowFoldsAreStratifiedAndSeeded) {
  const Dataset d = toy(3, 100, 1.0, 3);
  const std::vector<int> a = window_folds(d, 5, 4), b = window_folds(d, 5, 4),
                         c = window_folds(d, 5, 5);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
  for (int cl = 0; cl < 3; ++cl)
    for (int f = 0; f < 5; ++f) {
      int n = 0;
      for (size_t i = 0; i < d.windows.size(); ++i) n += d.windows[i].label == cl && a[i] == f;
      EXPECT_EQ(n, 20);
    }
}

TEST(TerrainTrain, SeparableDataIsLearnedAndTrainingIsDeterministic) {
  const Dataset d = toy(4, 100, 4.0, 5);
  const std::vector<int> feats = {0, 5, 9};
  const CvResult cv = cross_validate(d, feats, 5, 1, false, 1, TrainOptions{});
  EXPECT_GT(cv.accuracy_mean, 0.9);
  const Model m1 = train_model(d, all_rows(d), feats, TrainOptions{});
  const Model m2 = train_model(d, all_rows(d), feats, TrainOptions{});
  EXPECT_EQ(m1.serialize(), m2.serialize());
  EXPECT_EQ(m1.n_pairs(), 6);
  EXPECT_LE(m1.serialize().size(), kMaxModelBytes);
}

TEST(TerrainTrain, CrossValidationIsDeterministicForASeed) {
  const Dataset d = toy(3, 80, 1.0, 8);
  const CvResult a = cross_validate(d, {0, 5, 7}, 5, 2, false, 3, TrainOptions{});
  const CvResult b = cross_validate(d, {0, 5, 7}, 5, 2, false, 3, TrainOptions{});
  const CvResult g = cross_validate(d, {0, 5, 7}, 5, 2, true, 3, TrainOptions{});
  EXPECT_EQ(a.accuracy_mean, b.accuracy_mean);
  for (int t = 0; t < 3; ++t)
    for (int p = 0; p < 3; ++p) EXPECT_EQ(a.confusion.at(t, p), b.confusion.at(t, p));
  EXPECT_EQ(a.confusion.total(), 2 * 240);
  EXPECT_EQ(g.confusion.total(), 2 * 240);
}

TEST(TerrainTrain, AbsentClassNeverWins) {
  Dataset d = toy(3, 60, 4.0, 6);
  std::vector<int> rows;
  for (size_t i = 0; i < d.windows.size(); ++i)
    if (d.windows[i].label != 1) rows.push_back(static_cast<int>(i));
  const Model m = train_model(d, rows, {0}, TrainOptions{});
  const Classifier clf(m, HUGE_VAL);
  Classification r;
  for (const Window& w : d.windows) {
    clf.classify(w.features.data(), r);
    EXPECT_NE(r.class_id, 1);
  }
}

TEST(TerrainSelect, Figure3_8KeepsTheInformativeFeature) {
  const Dataset d = toy(3, 60, 1.5, 7);
  std::vector<int> feats;
  for (int f = 0; f < 12; ++f) feats.push_back(f);
  SelectionParams p;
  p.n_train = 1;
  const SelectionTrace t =
      select_features(d, rank_by(feats, wb_inverse(d, feats)), p, TrainOptions{}, nullptr, "WB");
  EXPECT_NE(std::find(t.selected.begin(), t.selected.end(), 0), t.selected.end());
  EXPECT_LT(t.selected.size(), feats.size());
  for (size_t i = 1; i < t.f1_history.size(); ++i)
    EXPECT_GE(t.f1_history[i] - t.f1_history[i - 1], p.threshold - 1e-12);
  EXPECT_EQ(union_of({1, 2, 3}, {3, 4, 1}), (std::vector<int>{1, 2, 3, 4}));
}

TEST(TerrainSelect, DefaultsAreTable3_5) {
  const YAML::Node ref = YAML::LoadFile(POLIBOT_DATA_DIR "/thesis-reference.json");
  const YAML::Node t = ref["terrain_learning"]["table_3_5_selection"];
  const SelectionParams p;
  EXPECT_EQ(p.n_min, t["n_min"].as<int>());
  EXPECT_DOUBLE_EQ(p.f1_min * 100, t["F1_min_pct"].as<double>());
  EXPECT_DOUBLE_EQ(p.threshold * 100, t["threshold_pct"].as<double>());
  EXPECT_EQ(p.n_train, t["n_train"].as<int>());
  EXPECT_DOUBLE_EQ(TrainOptions{}.C, ref["terrain_learning"]["table_3_1_svm"]["C"].as<double>());
}

TEST(TerrainDataset, CandumpLineParses) {
  can::CanFrame f;
  ASSERT_TRUE(parse_candump_line("(1700000000.012345) vcan0 150#0102030405060708", f));
  EXPECT_EQ(f.timestamp_us, 1700000000012345LL);
  EXPECT_EQ(f.id, 0x150u);
  EXPECT_EQ(f.dlc, 8);
  EXPECT_EQ(f.data[7], 0x08);
  EXPECT_FALSE(parse_candump_line("garbage", f));
}

TEST(TerrainDataset, SimRunLabelsFromTruthAndDropsMixedWindows) {
  const std::string dir = tmp_dir("mixed");
  const SimRun r = write_sim_run(dir, "run", {{0, 8.0}, {2, 8.0}}, 0.1, 11);
  const Dataset d = dataset_from_sim_run(r, load_proprio_params(kParams));
  EXPECT_EQ(d.class_names, sim_class_names());
  ASSERT_TRUE(d.windows_dropped.count("mixed_ground_truth"));
  EXPECT_GT(d.windows_dropped.at("mixed_ground_truth"), 0);
  std::set<int> labels;
  for (const Window& w : d.windows) labels.insert(w.label);
  EXPECT_EQ(labels, (std::set<int>{0, 2}));
  // CSV round trip is exact.
  d.save_csv(dir + "/ds.csv");
  const Dataset e = Dataset::load_csv(dir + "/ds.csv");
  ASSERT_EQ(e.windows.size(), d.windows.size());
  for (size_t i = 0; i < d.windows.size(); ++i)
    EXPECT_EQ(e.windows[i].features, d.windows[i].features);
}

TEST(TerrainTool, DatasetTrainOnCandumpAndLcmLogsWritesALoadableModel) {
  const std::string dir = tmp_dir("tool");
  std::string cmd = kTool + " dataset --out " + dir + "/ds.csv";
  int seed = 20;
  for (int m : {0, 1, 2}) {
    const SimRun r = write_sim_run(dir, "m" + std::to_string(m), {{m, 25.0}}, 0.1, seed++);
    cmd += " --can " + r.candump_path + " --lcm " + r.lcm_path + " --speed 0.1";
  }
  ASSERT_EQ(run(cmd), 0) << cmd;
  ASSERT_EQ(run(kTool + " train --data " + dir + "/ds.csv --features best --n-train 1 --out " +
                dir + "/model.pbtm"),
            0);
  const Model m = Model::load(dir + "/model.pbtm");
  EXPECT_EQ(m.class_names, sim_class_names());
  EXPECT_LE(fs::file_size(dir + "/model.pbtm"), kMaxModelBytes);
  ProprioConfig c = load_proprio_params(kParams);
  c.model_path = dir + "/model.pbtm";
  EXPECT_TRUE(load_configured_model(c).has_value());  // polibot-proprio accepts it
  // classify replays a candump log through the onboard pipeline with the model.
  const std::string out = dir + "/classify.txt";
  ASSERT_EQ(std::system((kTool + " classify --can " + dir + "/m2.log --model " + dir +
                         "/model.pbtm > " + out + " 2>&1")
                            .c_str()),
            0);
  std::ifstream cls(out);
  const std::string text((std::istreambuf_iterator<char>(cls)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("sand       difficulty high"), std::string::npos) << text;
  EXPECT_NE(text.find("filtered sand"), std::string::npos) << text;  // the temporal filter too
  // rank/select run on it too.
  EXPECT_EQ(run(kTool + " rank --data " + dir + "/ds.csv --json " + dir + "/rank.json"), 0);
  EXPECT_EQ(
      run(kTool + " select --data " + dir + "/ds.csv --n-train 1 --json " + dir + "/sel.json"), 0);
  EXPECT_TRUE(YAML::LoadFile(dir + "/sel.json")["best"].IsSequence());
  // Bad option is an error.
  EXPECT_NE(run(kTool + " train --data " + dir + "/ds.csv --out x --bogus 1"), 0);
}

TEST(TerrainTool, SameFeaturesAndClassesOnlineAndOffline) {
  const std::string dir = tmp_dir("online_offline");
  ProprioConfig cfg = load_proprio_params(kParams);
  cfg.model_path.clear();
  cfg.pipeline.max_abs_z = 1e300;  // compare every window the dataset keeps
  Dataset train;
  int seed = 40;
  for (int m : {0, 1, 2})
    train.append(dataset_from_sim_run(
        write_sim_run(dir, "t" + std::to_string(m), {{m, 20.0}}, 0.1, seed++), cfg));
  // Moments and spectral features alike (every third feature: 80, the most terrain_class_t
  // carries).
  std::vector<int> feats;
  for (int f : train.available_features())
    if (f % 3 == 0) feats.push_back(f);
  ASSERT_EQ(feats.size(), 80u);
  const Model model = train_model(train, all_rows(train), feats, TrainOptions{});
  ASSERT_TRUE(model.uses_spectral());
  // A test drive over all three materials, through the node and through the dataset code.
  const auto log = synth_drive({{2, 9.0}, {0, 9.0}, {1, 9.0}}, 0.1, 99);
  SimRun r;
  r.candump_path = dir + "/drive.log";
  r.lcm_path = dir + "/drive.lcm";
  r.name = "drive";
  polibot::proprio::testing::write_candump(log.frames, r.candump_path);
  polibot::proprio::testing::write_truth_log(log.truth, r.lcm_path);
  const Dataset offline = dataset_from_sim_run(r, cfg);
  ASSERT_GE(offline.windows.size(), 15u);

  ProprioNode node(cfg, model);
  core::RecordingSink sink;
  core::RecordingCanSink can_sink;
  core::NodeOutputs out{sink, can_sink};
  size_t i = 0;
  for (int64_t tick = log.frames.front().timestamp_us; tick <= log.frames.back().timestamp_us;
       tick += node.period_us()) {
    while (i < log.frames.size() && log.frames[i].timestamp_us <= tick)
      node.on_can(log.frames[i++]);
    node.step(tick, out);
  }
  const auto online = sink.decode_all<terrain_class_t>(msgs::kTerrain);
  const Classifier clf(model, HUGE_VAL);
  int matched = 0, correct = 0;
  for (const Window& w : offline.windows) {
    const terrain_class_t* on = nullptr;
    for (const auto& t : online)
      if (t.utime == w.end_us) on = &t;
    ASSERT_NE(on, nullptr) << w.end_us;
    ASSERT_EQ(on->reason, +terrain_class_t::REASON_OK) << on->reason_detail;
    ASSERT_EQ(on->window_start_utime, w.start_us);
    ASSERT_EQ(on->n_features, model.n_features());
    for (int f = 0; f < model.n_features(); ++f)
      ASSERT_EQ(on->features[f], w.features[model.feature_index[f]]) << f;  // bit-identical
    Classification c;
    clf.classify(w.features.data(), c);
    EXPECT_EQ(on->class_id, c.class_id);
    for (int p = 0; p < c.n_pairs; ++p) EXPECT_EQ(on->decision_values[p], c.decision[p]);
    ++matched;
    correct += c.class_id == w.label;
  }
  EXPECT_EQ(matched, static_cast<int>(offline.windows.size()));
  EXPECT_GT(correct, matched * 9 / 10);  // and the synthetic terrains are recognised
}

TEST(TerrainTool, ExtrapolateTrainsAtOneSpeedAndTestsAnother) {
  const std::string dir = tmp_dir("extrapolate");
  std::ofstream manifest(dir + "/runs.txt");
  int seed = 60;
  for (double v : {0.1, 0.15})
    for (int m : {0, 1, 2}) {
      const std::string name =
          "m" + std::to_string(m) + "_v" + std::to_string(static_cast<int>(v * 100));
      const SimRun r = write_sim_run(dir, name, {{m, 20.0}}, v, seed++);
      manifest << name << ".log " << name << ".lcm " << v << "\n";
    }
  manifest.close();
  ASSERT_EQ(run(kTool + " extrapolate --data " + dir +
                "/runs.txt --train-speed 0.1 --test-speed 0.15 --features full --json " + dir +
                "/x.json"),
            0);
  const YAML::Node j = YAML::LoadFile(dir + "/x.json");
  EXPECT_GT(j["n_test_windows"].as<int>(), 0);
  EXPECT_GE(j["accuracy"].as<double>(), 0.0);
  EXPECT_LE(j["accuracy"].as<double>(), 1.0);
}

TEST(TerrainTool, VulpiEvalReportsEveryProtocolTheShippedSetAndTheFilter) {
  const std::string data = std::string(POLIBOT_DATA_DIR "/vulpi");
  ASSERT_TRUE(fs::exists(data)) << data << " is part of the repository";
  const std::string dir = tmp_dir("vulpi");
  const std::string json = dir + "/vulpi.json";
  // Reduced evaluation (make bench runs the full one: 10 repeats, 2 nested repeats, n_train 5).
  ASSERT_EQ(run(kTool + " eval --data " + data + " --json " + json +
                " --repeats 1 --nested-repeats 1 --n-train 1"),
            0);
  const YAML::Node j = YAML::LoadFile(json);
  for (const char* k :
       {"accuracy", "accuracy_block", "accuracy_grouped", "macro_f1", "macro_f1_block",
        "macro_f1_grouped", "per_class", "n_windows", "n_features_selected", "model_bytes",
        "protocols", "windows_dropped", "input_rate_hz", "filter"})
    EXPECT_TRUE(j[k].IsDefined()) << k;
  EXPECT_EQ(j["classes"].size(), 4u);
  // Husky data: IMU, left/right wheel speed, left current -> S4, S6..S11, S18, S19; no load cell,
  // PWM or voltage, so those signals are left out, not faked.
  std::vector<std::string> sig;
  for (const auto& s : j["signals"]) sig.push_back(s.as<std::string>());
  EXPECT_EQ(sig,
            (std::vector<std::string>{"S4", "S6", "S7", "S8", "S9", "S10", "S11", "S18", "S19"}));
  EXPECT_EQ(j["sets"]["full"]["n_features_selected"].as<int>(), 36);  // 4 moments x 9 signals
  EXPECT_EQ(j["sets"]["direct"]["n_features_selected"].as<int>(), 28);
  EXPECT_EQ(j["sets"]["all"]["n_features_selected"].as<int>(), 9 * (4 + kNumSpectral));
  EXPECT_EQ(j["per_class"].size(), 4u);
  EXPECT_GT(j["n_windows"].as<int>(), 500);
  EXPECT_NEAR(j["input_rate_hz"]["imu"][0].as<double>(), 50, 1);
  EXPECT_NEAR(j["input_rate_hz"]["pro"][1].as<double>(), 15, 1);
  // Drops are rare and every one has a reason.
  int64_t dropped = 0;
  for (const auto& kv : j["windows_dropped"]) dropped += kv.second.as<int64_t>();
  EXPECT_LT(dropped, j["n_windows"].as<int64_t>() / 10);
  for (const char* set : {"direct", "full", "best", "all", "selected"}) {
    const YAML::Node s = j["sets"][set];
    for (const char* p : {"windows", "blocks", "runs"}) {
      EXPECT_TRUE(s["protocols"][p]["confusion"].IsSequence()) << set << " " << p;
      EXPECT_TRUE(fs::exists(dir + "/vulpi_" + std::string(set) + "_" + p + ".png")) << set << p;
    }
    // Random window folds leak neighbouring windows; run-grouped folds cannot be easier.
    EXPECT_GT(s["accuracy"].as<double>(), s["accuracy_grouped"].as<double>()) << set;
  }
  EXPECT_LE(j["sets"]["selected"]["model_bytes"].as<int>(), 4096);
  EXPECT_LE(j["model_bytes"].as<int>(), 4096);
  // Published plain linear SVM on this data (4 moments of 10 signals, 5-fold over windows):
  // 83.3 % (Vulpi et al. 2021, see data/README.md). The direct set must not be worse.
  EXPECT_GE(j["sets"]["direct"]["accuracy"].as<double>(), 0.833);
  // The shipped configuration (plateau selection inside each training fold) selects more than
  // Fig. 3.8's handful and beats the moments-only set on contiguous blocks.
  EXPECT_GT(j["n_features_selected"].as<int>(), j["sets"]["best"]["n_features_selected"].as<int>());
  EXPECT_GT(j["accuracy_block"].as<double>(), j["sets"]["full"]["accuracy_block"].as<double>());
  // The temporal filter helps on contiguous runs.
  const YAML::Node f = j["filter"]["blocks"]["per_run"];
  EXPECT_GT(f["filtered_accuracy"].as<double>(), f["raw_accuracy"].as<double>());
  EXPECT_NEAR(f["raw_accuracy"].as<double>(), j["accuracy_block"].as<double>(), 1e-9);
}
