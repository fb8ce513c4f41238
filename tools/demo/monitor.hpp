#pragma once
// The demo monitor's state (polibot-demo-monitor): the LCM messages of a running (or logged)
// stack -> progress lines, summary.json and report.png.
//
//   Monitor mon;
//   mon.on_message(channel, bytes, size);   // every message, live or from a log
//   mon.write_summary(dir, wall_s, "planner finished");  mon.write_report(dir, dtm);
//
// Validate at the edge, then trust (issue 16): on_message decodes into a scratch copy, checks it
// (monitor_input.hpp) and applies it only when it passes; rejections are counted per channel and
// reason and reported in summary.json ("input_rejects") and on the console. Tables keyed by names
// from the network (processes, unknown-window reasons) are bounded.
//
// summary.json is written by one function per block (summary_run, summary_terrain, ...), each
// writing its keys through a JsonWriter; a new block is one more such function called from
// summary_json().
#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "monitor_input.hpp"
#include "polibot/maps/dtm.hpp"

namespace cv {
class Mat;
}

namespace polibot::demo {

// Motor energy from a candump log (issue 19): every MC_L/R_STATUS2 frame (100 Hz) holds the motor
// current I, the PWM duty d and the bus voltage V; the H-bridge's bus current is d I, so the power
// drawn is P = V d I [W] (negative when regenerating), held until the next frame of the same
// controller (gaps over 0.1 s count 0.1 s). Lines that do not parse and frames the codec rejects
// are counted, never used. ok == false: no STATUS2 frame (or no file).
struct EnergyResult {
  double joules = 0;
  int64_t frames = 0, rejected = 0;
  bool ok = false;
};
EnergyResult motor_energy(const std::string& candump_path);

// The channels the monitor reads.
extern const char* const kMonitorChannels[8];

class Monitor {
 public:
  // One encoded LCM message; channels the monitor does not read are ignored.
  void on_message(const std::string& channel, const uint8_t* data, int size);

  void print_progress(double wall_s) const;
  bool finished() const;
  bool reached() const;
  double sim_time_s() const { return have_truth_ ? (truth_.utime - t0_) * 1e-6 : 0.0; }
  const InputRejects& rejects() const { return rejects_; }

  // The summary text (wall_s < 0: no wall-clock fields, for logs: same log, same bytes).
  std::string summary_json(double wall_s, const std::string& end_reason) const;
  // Writes dir/summary.json and prints it.
  void write_summary(const std::string& dir, double wall_s, const std::string& end_reason) const;
  // Writes dir/report.png (the map panels when dtm is given).
  void write_report(const std::string& dir, const maps::Dtm* dtm) const;
  // Motor energy of the run (from the candump log, motor_energy()), reported in summary.json.
  void set_energy(const EnergyResult& e) { energy_ = e; }

 private:
  struct Sample {
    double t_s, x, y, dist_goal, pitch_pred, pitch_meas;
    int difficulty;                // predicted at that time (-1 unknown)
    double est_x, est_y;           // last POLIBOT_POSE [m] (NaN before the first)
    double slip_est, slip_true;    // left track slip: POLIBOT_ODOMETRY's, the simulator's (NaN: none)
  };
  // One replan as the planner reported it (n_replans went up); truth position [m], s since start.
  struct ReplanEvent {
    double t_s, x, y;
    int reason;
    std::string detail;
  };
  // Where a terrain class was felt (truth position at the window's end), material 0..2 / -1.
  struct FeltPoint {
    double x, y;
    int material;
  };
  static constexpr size_t kMaxReplanEvents = 64;  // bounded tables (the rest counted)
  static constexpr size_t kMaxFeltPoints = 8192;
  struct TruthXY {
    int64_t t;
    double x, y, dist, yaw_rate, slip[2];
  };
  struct Frame;  // report geometry

  template <class M>
  void accept(const std::string& channel, M& scratch, const uint8_t* d, int size,
              Reject (Monitor::*apply)(const M&));
  Reject apply(const sim_ground_truth_t& m);
  Reject apply(const pose_t& m);
  Reject apply(const odometry_state_t& m);
  Reject apply(const terrain_class_t& m);
  Reject apply(const suspension_state_t& m);
  Reject apply(const planner_status_t& m);
  Reject apply(const path_t& m);
  Reject apply(const health_t& m);
  void record_sample(const sim_ground_truth_t& m);
  void record_terrain_truth(const sim_ground_truth_t& m);  // before truth_ = m
  void record_replan(const planner_status_t& m);           // before status_ = m
  void record_felt(const terrain_class_t& m);
  int window_label(const terrain_class_t& m, bool& mixed) const;
  const TruthXY* truth_at(int64_t utime) const;
  double pitch_percentile(double q) const;

  void summary_run(JsonWriter& j, double wall_s, const std::string& end_reason) const;
  void summary_terrain(JsonWriter& j) const;
  void summary_suspension(JsonWriter& j) const;
  void summary_localization(JsonWriter& j) const;
  void summary_processes(JsonWriter& j, double wall_s) const;
  void summary_inputs(JsonWriter& j) const;
  void summary_feedback(JsonWriter& j) const;

  void draw_map(cv::Mat& img, const maps::Dtm& dtm, const Frame& f) const;
  void draw_paths(cv::Mat& img, const Frame& f) const;
  void draw_potential(cv::Mat& img, const maps::Dtm& dtm, const Frame& f) const;
  void draw_timelines(cv::Mat& img, const Frame& f) const;
  void draw_feedback(cv::Mat& img, const maps::Dtm* dtm, const Frame& f) const;

  // scratch copies (decoded, checked, then applied)
  sim_ground_truth_t truth_in_{};
  pose_t pose_in_{};
  odometry_state_t odo_in_{};
  terrain_class_t terrain_in_{};
  suspension_state_t susp_in_{};
  planner_status_t status_in_{};
  path_t path_in_{};
  health_t health_in_{};
  InputRejects rejects_;

  static constexpr int kTruthRing = 64;
  TruthXY truth_ring_[kTruthRing] = {};
  int64_t truth_head_ = 0;
  double loc_d0_ = -1, loc_sum2_ = 0, loc_max_ = 0, loc_final_ = 0, loc_dist_ = 0;
  double slip_sum2_ = 0, enc_final_ = 0, encgyro_final_ = 0;
  int64_t loc_n_ = 0, slip_n_ = 0, odo_msgs_ = 0, odo_hazards_ = 0;
  sim_ground_truth_t truth_{};
  planner_status_t status_{};
  suspension_state_t susp_{};
  terrain_class_t last_terrain_{};
  bool have_truth_ = false, have_status_ = false;
  int64_t t0_ = -1, last_sample_ = 0;
  std::vector<std::pair<int64_t, int8_t>> truth_hist_;
  std::vector<Sample> samples_;
  std::vector<path_t> global_paths_;  // the first (prior) plan and the last 49 new ones
  // terrain feedback (monitor_feedback.cpp)
  std::vector<ReplanEvent> replans_;
  std::vector<FeltPoint> felt_;
  int64_t replans_dropped_ = 0, felt_dropped_ = 0;
  EnergyResult energy_;
  double sand_m_ = 0, sink_sum_ = 0, sink_peak_ = 0, slip_truth_sum_ = 0, slip_truth_peak_ = 0;
  int64_t sink_n_ = 0, slip_truth_n_ = 0, stall_t0_ = -1;
  double stall_x_ = 0, stall_y_ = 0, max_stall_s_ = 0;
  // localization panel: the last estimate
  double est_x_ = NAN, est_y_ = NAN, slip_est_ = NAN;
  std::map<std::string, health_t> health_;
  std::map<std::string, int> confusion_, reasons_;
  int windows_ = 0, unknown_windows_ = 0, labelled_windows_ = 0, mixed_windows_ = 0, correct_ = 0;
  int filtered_correct_ = 0;
  int last_difficulty_ = -1;
  double initial_distance_ = -1;
  double start_x_ = 0, start_y_ = 0;
  int64_t susp_msgs_ = 0, pitch_n_ = 0, low_tension_ = 0, lost_contact_ = 0;
  double pitch_err_sum_ = 0, pitch_err_max_ = 0, min_tension_ = 1e12, sigma_sum_ = 0;
  double pitch_err_max_t_ = 0;  // s since the first truth message
  static constexpr double kPitchBinDeg = 0.05;
  std::array<long, 400> pitch_hist_{};  // |predicted - measured| pitch, 0.05 deg bins
};

}  // namespace polibot::demo
