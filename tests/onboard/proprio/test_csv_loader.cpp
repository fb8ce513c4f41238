// CSV dataset loader (tools/terrain/src/csv_loader.hpp) on small synthetic fixtures written here:
// run discovery by pattern, unpaired files, different sample rates, timestamp gaps.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "csv_loader.hpp"
#include "polibot/proprio/proprio_node.hpp"

namespace fs = std::filesystem;
using namespace polibot::proprio;
using namespace polibot::terrain;

namespace {
const std::string kParams = POLIBOT_SOURCE_DIR "/onboard/proprio/params/proprio.yaml";

std::string fixture_dir(const std::string& name) {
  const fs::path p = fs::path(POLIBOT_BINARY_DIR) / "test_csv_loader_tmp" / name;
  fs::remove_all(p);
  fs::create_directories(p);
  return p.string();
}

// IMU file: rate_hz over duration_s, optional timestamp gap [gap_t0, gap_t1) with no rows.
void write_imu(const std::string& path, double rate_hz, double duration_s, double amp,
               uint64_t seed, double gap_t0 = -1, double gap_t1 = -1) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n(0, 1);
  std::ofstream o(path);
  o << "time,ax,ay,az,wx,wy,wz\n";  // another column order than data/vulpi
  for (int i = 0; i * (1.0 / rate_hz) <= duration_s; ++i) {
    const double t = i / rate_hz;
    if (t >= gap_t0 && t < gap_t1) continue;
    o << t << "," << amp * n(rng) << "," << amp * n(rng) << "," << 9.8 + amp * n(rng) << ","
      << 0.1 * amp * n(rng) << "," << 0.1 * amp * n(rng) << "," << 0.1 * n(rng) << "\n";
  }
}

void write_pro(const std::string& path, double rate_hz, double duration_s, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n(0, 0.02);
  std::ofstream o(path);
  o << "curL,time,velR,velL,curR\n";
  for (int i = 0; i * (1.0 / rate_hz) <= duration_s; ++i)
    o << 5 + n(rng) << "," << i / rate_hz << "," << 0.5 + n(rng) << "," << 0.5 + n(rng) << ",5\n";
}

bool has_warning(const Dataset& d, const std::string& part) {
  for (const auto& w : d.warnings)
    if (w.find(part) != std::string::npos) return true;
  return false;
}
}  // namespace

TEST(CsvLoader, RunsFoundByPatternWithAnyIdFormatAndUnpairedFilesSkipped) {
  const std::string dir = fixture_dir("pattern");
  fs::create_directories(dir + "/grass");
  fs::create_directories(dir + "/rock");
  write_imu(dir + "/grass/imu_00.csv", 50, 12, 0.2, 1);
  write_pro(dir + "/grass/pro_00.csv", 15, 12, 2);
  write_imu(dir + "/grass/imu_01.csv", 50, 12, 0.2, 3);
  write_pro(dir + "/grass/pro_01.csv", 15, 12, 4);
  write_pro(dir + "/grass/pro_02.csv", 15, 12, 5);  // no IMU file
  write_imu(dir + "/rock/imu_7.csv", 50, 12, 1.0, 6);
  write_pro(dir + "/rock/pro_007.csv", 15, 12, 7);  // pairs across zero padding
  write_imu(dir + "/rock/imu_b2.csv", 50, 12, 1.0, 8);
  write_pro(dir + "/rock/pro_b2.csv", 15, 12, 9);
  write_imu(dir + "/rock/imu_9.csv", 50, 12, 1.0, 10);  // no pro file
  std::vector<std::string> progress;
  const Dataset d = dataset_from_csv_dir(dir, load_proprio_params(kParams), 0,
                                         [&](const std::string& s) { progress.push_back(s); });
  EXPECT_EQ(d.class_names, (std::vector<std::string>{"grass", "rock"}));
  EXPECT_EQ(d.run_names, (std::vector<std::string>{"grass/0", "grass/1", "rock/7", "rock/b2"}));
  EXPECT_TRUE(has_warning(d, "pro_02.csv")) << "unpaired pro file named";
  EXPECT_TRUE(has_warning(d, "imu_9.csv")) << "unpaired imu file named";
  EXPECT_EQ(d.warnings.size(), 2u);
  bool printed = false;
  for (const auto& s : progress) printed |= s.find("pro_02.csv") != std::string::npos;
  EXPECT_TRUE(printed);
  EXPECT_GT(d.windows.size(), 30u);
  EXPECT_EQ(d.rate_hz, 50.0);  // the highest input rate
}

TEST(CsvLoader, DifferentRatesAreResampledOntoTheWindowClockAndReported) {
  const std::string dir = fixture_dir("rates");
  for (const char* c : {"a", "b"}) {
    fs::create_directories(dir + "/" + c);
    write_imu(dir + "/" + c + "/imu_1.csv", 100, 20, c[0] == 'a' ? 0.1 : 0.8, 11);
    write_pro(dir + "/" + c + "/pro_1.csv", 20, 20, 12);
  }
  const ProprioConfig cfg = load_proprio_params(kParams);
  const Dataset d = dataset_from_csv_dir(dir, cfg, 0, nullptr);
  EXPECT_EQ(d.rate_hz, 100.0);
  EXPECT_NEAR(d.input_rate_hz.at("imu").first, 100.0, 1e-6);
  EXPECT_NEAR(d.input_rate_hz.at("pro").second, 20.0, 1e-6);
  const double window_s = cfg.pipeline.window_samples / cfg.pipeline.rate_hz;
  EXPECT_EQ(d.window_samples, static_cast<int>(std::lround(window_s * 100)));
  // 20 s, 1 s hop: ~19 reports per run; only the warm-up one is dropped (nothing else is wrong).
  EXPECT_EQ(d.dropped_total(),
            d.windows_dropped.count("warmup") ? d.windows_dropped.at("warmup") : -1);
  EXPECT_EQ(d.windows_dropped.at("warmup"), 2);
  EXPECT_GE(d.windows.size(), 34u);
  // The IMU at 100 Hz resampled onto a 50 Hz clock (box mean) still works and is reported.
  const Dataset e = dataset_from_csv_dir(dir, cfg, 50, nullptr);
  EXPECT_EQ(e.rate_hz, 50.0);
  EXPECT_EQ(e.windows.size(), d.windows.size());
  // Spectral features of a_z differ between the quiet and the rough class.
  const int az_band1 = kNumMomentFeatures + kAz * kNumSpectral;
  EXPECT_LT(d.windows.front().features[az_band1] + 1, d.windows.back().features[az_band1]);
}

TEST(CsvLoader, WindowsAcrossATimestampGapAreDroppedWithTheReason) {
  const std::string dir = fixture_dir("gap");
  fs::create_directories(dir + "/a");
  fs::create_directories(dir + "/b");
  const double g0 = 10.0, g1 = 13.0;  // IMU rows missing in [10 s, 13 s)
  write_imu(dir + "/a/imu_1.csv", 50, 30, 0.2, 21, g0, g1);
  write_pro(dir + "/a/pro_1.csv", 15, 30, 22);
  write_imu(dir + "/b/imu_1.csv", 50, 30, 0.9, 23);
  write_pro(dir + "/b/pro_1.csv", 15, 30, 24);
  const ProprioConfig cfg = load_proprio_params(kParams);
  const Dataset d = dataset_from_csv_dir(dir, cfg, 50, nullptr);
  ASSERT_TRUE(d.windows_dropped.count("timestamp_gap"));
  // Expected independently: clock ticks k/50 s; a full window (window_samples ticks, reported every
  // hop_samples) is dropped if one of its ticks lies strictly inside the gap between the last IMU
  // row before it and the first after it.
  const double last_before = std::ceil(g0 * 50 - 1e-9) / 50 - 0.02, first_after = g1;
  const int n = static_cast<int>(std::floor(30 * 50.0)) + 1;
  int expected = 0;
  for (int k = d.hop_samples - 1; k < n; k += d.hop_samples) {
    if (k + 1 < d.window_samples) continue;
    bool in_gap = false;
    for (int i = k + 1 - d.window_samples; i <= k; ++i) {
      const double t = i / 50.0;
      in_gap |= t > last_before + 1e-9 && t < first_after - 1e-9;
    }
    expected += in_gap;
  }
  EXPECT_EQ(d.windows_dropped.at("timestamp_gap"), expected);
  for (const Window& w : d.windows) {
    if (w.label == 0) {
      EXPECT_TRUE(w.end_us <= last_before * 1e6 + 1 || w.start_us >= first_after * 1e6 - 1);
    }
  }
}

TEST(CsvLoader, BadRowsAreSkippedAndCountedAndTheToolPrintsDropsByReason) {
  const std::string dir = fixture_dir("bad_rows");
  for (const char* c : {"a", "b"}) {
    fs::create_directories(dir + "/" + c);
    write_imu(dir + "/" + c + "/imu_3.csv", 50, 15, 0.3, 31, 5.0, 6.0);
    write_pro(dir + "/" + c + "/pro_3.csv", 15, 15, 32);
  }
  std::ofstream(dir + "/a/imu_3.csv", std::ios::app)
      << "15.5,nan,0,0,0,0,0\n15.6,,1,2,3,4,5\n1.0,0,0,0,0,0,0\n";
  const Dataset d = dataset_from_csv_dir(dir, load_proprio_params(kParams), 0, nullptr);
  EXPECT_TRUE(has_warning(d, "2 rows with a non-numeric cell"));
  EXPECT_TRUE(has_warning(d, "1 rows with a timestamp not after"));
  const std::string out = dir + "/console.txt";
  const std::string tool = std::string(POLIBOT_BINARY_DIR) + "/bin/polibot-terrain";
  ASSERT_EQ(std::system((tool + " dataset --csv-dir " + dir + " --out " + dir + "/ds.csv > " + out +
                         " 2>/dev/null")
                            .c_str()),
            0);
  std::ifstream in(out);
  std::stringstream ss;
  ss << in.rdbuf();
  EXPECT_NE(ss.str().find("timestamp_gap"), std::string::npos) << ss.str();
  EXPECT_NE(ss.str().find("warmup"), std::string::npos) << ss.str();
  const Dataset back = Dataset::load_csv(dir + "/ds.csv");  // drops survive the round trip
  EXPECT_EQ(back.windows_dropped, d.windows_dropped);
  EXPECT_EQ(back.input_rate_hz.size(), 2u);
}
