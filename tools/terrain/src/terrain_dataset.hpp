#pragma once
// Windows + labels for terrain learning, built with the onboard pipeline (polibot_proprio), so the
// features are exactly those polibot-proprio computes online for the same samples.
//  - simulator runs: a candump log of the rover's CAN frames (polibot-proprio's input) + an LCM log
//    with POLIBOT_SIM_TRUTH (sim_ground_truth_t.material, the label, both tracks must agree over
//    the whole window). Frames are sampled like the node: ticks every 1/sample_rate_hz starting
//    at the first frame's timestamp, each tick taking the frames with timestamp <= tick first.
//  - CSV datasets laid out like data/vulpi: one folder per class, each run a pair imu_<ID>.csv +
//    pro_<ID>.csv (csv_loader.hpp: any ID format, unpaired files skipped with a warning, any
//    sample rates resampled onto the window clock, windows across timestamp gaps dropped);
//    columns read by name; signals whose inputs a dataset lacks are left out (not faked).
// Every window that is not kept is counted by reason in Dataset::windows_dropped.
#include <array>
#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "polibot/proprio/proprio_node.hpp"
#include "polibot/proprio/signals.hpp"

namespace polibot::terrain {

using proprio::kNumFeatures;

struct Window {
  std::array<double, kNumFeatures> features{};
  int label = -1;
  int run = -1;
  int64_t start_us = 0, end_us = 0;
};

struct Dataset {
  std::vector<std::string> class_names;
  std::vector<std::string> run_names;
  std::vector<double> run_speed_m_s;  // nominal speed per run (NaN if unknown)
  uint32_t signal_mask = 0;           // signals present in every window
  int window_samples = 0, hop_samples = 0;
  double rate_hz = 0;
  std::vector<Window> windows;
  // Windows not kept, by reason: the pipeline's (reason_key(): warmup, missing_sensor,
  // stale_sensor, not_moving, out_of_range), timestamp_gap (CSV), mixed_ground_truth (simulator).
  std::map<std::string, int64_t> windows_dropped;
  // Input streams' sample rates (stream name -> min, max over runs), Hz; warnings of the loader.
  std::map<std::string, std::pair<double, double>> input_rate_hz;
  std::vector<std::string> warnings;
  int64_t dropped_total() const;
  double extraction_s = 0;  // time spent in the pipeline (signals + moments), s
  int64_t samples = 0;

  std::vector<int> available_features() const;  // features of signal_mask
  void save_csv(const std::string& path) const;
  static Dataset load_csv(const std::string& path);
  // Appends another dataset with the same classes/window (runs renumbered).
  void append(const Dataset& other);
};

using Progress = std::function<void(const std::string&)>;

// Key of a pipeline Reason in Dataset::windows_dropped ("not_moving", ...).
std::string reason_key(proprio::Reason r);

struct SimRun {
  std::string candump_path, lcm_path;
  double speed_m_s = 0;  // nominal (for extrapolate); NaN if unknown
  std::string name;
};
// Class names of simulator datasets, index = sim_ground_truth_t MATERIAL_*.
const std::vector<std::string>& sim_class_names();
// One simulator run (candump + LCM truth log).
Dataset dataset_from_sim_run(const SimRun& run, const proprio::ProprioConfig& config);
// A manifest: one run per line "candump_path lcm_path [speed_m_s]" (relative to the manifest;
// '#' comments).
std::vector<SimRun> read_manifest(const std::string& path);

// candump -L line "(sec.usec) iface ID#HEX" -> frame; false if not a frame line.
bool parse_candump_line(const std::string& line, can::CanFrame& frame);

// Replays frames through a CanSampler + TerrainPipeline like ProprioNode does; calls on_window for
// every hop report. Ticks: first frame time + k * period, frames with timestamp <= tick first.
void replay_frames(const std::vector<can::CanFrame>& frames, const proprio::ProprioConfig& config,
                   const proprio::Model* model, const std::function<void(int64_t tick_us)>& on_tick,
                   const std::function<void(const proprio::WindowReport&)>& on_window);

}  // namespace polibot::terrain
