#include "monitor.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <fstream>

#include "polibot/msgs/channels.hpp"

namespace polibot::demo {

const char* const kMonitorChannels[8] = {
    msgs::kSimTruth,   msgs::kPose,          msgs::kOdometry,   msgs::kTerrain,
    msgs::kSuspension, msgs::kPlannerStatus, msgs::kPathGlobal, msgs::kHealth};

namespace {
const char* kMaterialNames[] = {"paved", "gravel", "sand"};

// The reason of an unknown window with its numbers as '#' ("# samples out of range ...",
// "feature S#M# is # sd from the training mean (limit #)"): one table entry per kind of reason.
std::string reason_kind(const std::string& detail) {
  std::string out;
  for (size_t i = 0; i < detail.size();) {
    const bool sign = detail[i] == '-' && i + 1 < detail.size() &&
                      std::isdigit(static_cast<unsigned char>(detail[i + 1]));
    if (!sign && !std::isdigit(static_cast<unsigned char>(detail[i]))) {
      out += detail[i++];
      continue;
    }
    i += sign;
    while (i < detail.size() &&
           (std::isdigit(static_cast<unsigned char>(detail[i])) || detail[i] == '.'))
      ++i;
    out += '#';
  }
  return out;
}
}  // namespace

template <class M>
void Monitor::accept(const std::string& channel, M& scratch, const uint8_t* d, int size,
                     Reject (Monitor::*apply_fn)(const M&)) {
  Reject r = decode_and_check(scratch, d, size);
  if (r == Reject::kNone) r = (this->*apply_fn)(scratch);
  if (r != Reject::kNone) rejects_.add(channel, r);
}

void Monitor::on_message(const std::string& ch, const uint8_t* d, int size) {
  if (ch == msgs::kSimTruth)
    accept<sim_ground_truth_t>(ch, truth_in_, d, size, &Monitor::apply);
  else if (ch == msgs::kPose)
    accept<pose_t>(ch, pose_in_, d, size, &Monitor::apply);
  else if (ch == msgs::kOdometry)
    accept<odometry_state_t>(ch, odo_in_, d, size, &Monitor::apply);
  else if (ch == msgs::kTerrain)
    accept<terrain_class_t>(ch, terrain_in_, d, size, &Monitor::apply);
  else if (ch == msgs::kSuspension)
    accept<suspension_state_t>(ch, susp_in_, d, size, &Monitor::apply);
  else if (ch == msgs::kPlannerStatus)
    accept<planner_status_t>(ch, status_in_, d, size, &Monitor::apply);
  else if (ch == msgs::kPathGlobal)
    accept<path_t>(ch, path_in_, d, size, &Monitor::apply);
  else if (ch == msgs::kHealth)
    accept<health_t>(ch, health_in_, d, size, &Monitor::apply);
}

Reject Monitor::apply(const sim_ground_truth_t& m) {
  // The simulation time: monotonic, bounded steps (one bad stamp must not end the run).
  if (have_truth_ && (m.utime < truth_.utime || m.utime - truth_.utime > kMaxTimeJumpUs))
    return Reject::kTime;
  record_terrain_truth(m);  // against the previous truth_
  truth_ = m;
  truth_ring_[truth_head_++ % kTruthRing] = {m.utime,
                                             m.pose.position_m[0],
                                             m.pose.position_m[1],
                                             m.distance_travelled_m,
                                             m.pose.angular_velocity_rad_s[2],
                                             {m.slip[0], m.slip[1]}};
  if (!have_truth_) {
    start_x_ = m.pose.position_m[0];
    start_y_ = m.pose.position_m[1];
  }
  have_truth_ = true;
  if (t0_ < 0) t0_ = m.utime;
  // Ground-truth material history for window labelling (both tracks on the same material).
  truth_hist_.push_back({m.utime, m.material[0] == m.material[1] ? m.material[0] : int8_t{-2}});
  if (truth_hist_.size() > 4000) truth_hist_.erase(truth_hist_.begin(), truth_hist_.begin() + 1000);
  record_sample(m);
  return Reject::kNone;
}

void Monitor::record_sample(const sim_ground_truth_t& m) {
  if (!have_status_ || (!samples_.empty() && m.utime - last_sample_ < 200000)) return;
  last_sample_ = m.utime;
  samples_.push_back({(m.utime - t0_) * 1e-6, m.pose.position_m[0], m.pose.position_m[1],
                      status_.distance_to_goal_m, susp_.pitch_predicted_rad, m.pose.rpy_rad[1],
                      last_difficulty_, est_x_, est_y_, slip_est_, m.slip[0]});
}

// Localization score: POLIBOT_POSE (the estimator's, or the simulator's noisy one) against the
// truth at the same time stamp.
Reject Monitor::apply(const pose_t& m) {
  est_x_ = m.position_m[0];  // for the report's estimated path
  est_y_ = m.position_m[1];
  const TruthXY* t = truth_at(m.utime);
  if (!t) return Reject::kNone;
  if (loc_d0_ < 0) loc_d0_ = t->dist;
  const double e = std::hypot(m.position_m[0] - t->x, m.position_m[1] - t->y);
  loc_sum2_ += e * e;
  loc_max_ = std::max(loc_max_, e);
  loc_final_ = e;
  loc_dist_ = t->dist - loc_d0_;
  ++loc_n_;
  return Reject::kNone;
}

// Slips of POLIBOT_ODOMETRY against the truth on straight driving (|r| < 0.05 rad/s,
// |u| > 0.05 m/s: there the simulator's slip 1 - v / u is Eqs. 3.70-3.71).
Reject Monitor::apply(const odometry_state_t& m) {
  ++odo_msgs_;
  odo_hazards_ = m.hazard_raised;
  if (m.status != odometry_state_t::STATUS_INITIALIZING) slip_est_ = m.slip[0];
  const TruthXY* t = truth_at(m.utime);
  if (!t || m.status == odometry_state_t::STATUS_INITIALIZING) return Reject::kNone;
  enc_final_ = std::hypot(m.encoder_pose[0] - t->x, m.encoder_pose[1] - t->y);
  encgyro_final_ = std::hypot(m.encoder_gyro_pose[0] - t->x, m.encoder_gyro_pose[1] - t->y);
  if (std::abs(t->yaw_rate) >= 0.05) return Reject::kNone;
  for (int s = 0; s < 2; ++s) {
    if (std::abs(m.track_speed_m_s[s]) < 0.05) continue;
    slip_sum2_ += (m.slip[s] - t->slip[s]) * (m.slip[s] - t->slip[s]);
    ++slip_n_;
  }
  return Reject::kNone;
}

// The material under both tracks during the whole window (-1: none known; mixed: several).
int Monitor::window_label(const terrain_class_t& m, bool& mixed) const {
  int label = -1;
  mixed = false;
  for (const auto& h : truth_hist_) {
    if (h.first < m.window_start_utime || h.first > m.utime) continue;
    if (h.second < 0)
      mixed = true;
    else if (label < 0)
      label = h.second;
    else if (label != h.second)
      mixed = true;
  }
  return label;
}

Reject Monitor::apply(const terrain_class_t& m) {
  ++windows_;
  last_terrain_ = m;
  last_difficulty_ = m.difficulty;
  if (m.class_id == terrain_class_t::CLASS_UNKNOWN) {
    ++unknown_windows_;
    std::string why =
        m.reason_detail.empty() ? std::to_string(m.reason) : reason_kind(m.reason_detail);
    if (!reasons_.count(why) && static_cast<int>(reasons_.size()) >= kMaxReasons - 1)
      why = "other";  // bounded table
    reasons_[why]++;
    return Reject::kNone;
  }
  record_felt(m);
  bool mixed = false;
  const int label = window_label(m, mixed);
  if (label < 0 || label > 2 || mixed) {
    ++mixed_windows_;
    return Reject::kNone;
  }
  ++labelled_windows_;
  correct_ += m.class_name == kMaterialNames[label];
  // The temporal filter's decision (published next to the raw one), on the same windows.
  filtered_correct_ += m.filtered_class_name == kMaterialNames[label];
  std::string cell = std::string(kMaterialNames[label]) + "->" + m.class_name;
  if (!confusion_.count(cell) && confusion_.size() >= 3 * 9) cell = "other";  // bounded table
  confusion_[cell]++;
  return Reject::kNone;
}

Reject Monitor::apply(const suspension_state_t& m) {
  susp_ = m;
  ++susp_msgs_;
  if (m.status != suspension_state_t::STATUS_OK) return Reject::kNone;
  const double err = std::fabs(m.pitch_predicted_rad - m.pitch_measured_rad);
  pitch_err_sum_ += err;
  if (err > pitch_err_max_) {
    pitch_err_max_ = err;
    pitch_err_max_t_ = t0_ >= 0 ? (m.utime - t0_) * 1e-6 : 0.0;
  }
  // Fixed 0.05 deg bins (the last one open-ended) for the percentiles: bounded memory.
  const double bin = std::min(err * 180 / M_PI / kPitchBinDeg, pitch_hist_.size() - 1.0);
  ++pitch_hist_[static_cast<size_t>(bin)];
  ++pitch_n_;
  for (int s = 0; s < 2; ++s) {
    min_tension_ = std::min({min_tension_, m.side[s].tension_n[0], m.side[s].tension_n[1]});
    sigma_sum_ += m.side[s].sigma_n;
  }
  low_tension_ += m.low_tension_warning;
  lost_contact_ += m.lost_contact_warning;
  return Reject::kNone;
}

Reject Monitor::apply(const planner_status_t& m) {
  record_replan(m);
  status_ = m;
  have_status_ = true;
  if (initial_distance_ < 0 && m.distance_to_goal_m > 0) initial_distance_ = m.distance_to_goal_m;
  return Reject::kNone;
}

Reject Monitor::apply(const path_t& m) {
  // The planner republishes its global path every second: keep only new paths (replans).
  const auto same = [&](const path_t& p) {
    return p.n_points == m.n_points && p.n_points > 0 &&
           p.x_m[p.n_points - 1] == m.x_m[m.n_points - 1] &&
           p.y_m[p.n_points - 1] == m.y_m[m.n_points - 1] && p.x_m[0] == m.x_m[0] &&
           p.y_m[0] == m.y_m[0];
  };
  if (global_paths_.empty() || !same(global_paths_.back())) global_paths_.push_back(m);
  if (global_paths_.size() > 50) global_paths_.erase(global_paths_.begin() + 1);  // keep the prior
  return Reject::kNone;
}

Reject Monitor::apply(const health_t& m) {
  if (!health_.count(m.process) && static_cast<int>(health_.size()) >= kMaxProcesses)
    return Reject::kTooMany;
  health_[m.process] = m;
  return Reject::kNone;
}

const Monitor::TruthXY* Monitor::truth_at(int64_t utime) const {
  for (int i = 0; i < kTruthRing; ++i)
    if (truth_ring_[i].t == utime && utime > 0) return &truth_ring_[i];
  return nullptr;
}

// Upper edge of the bin holding quantile q (deg).
double Monitor::pitch_percentile(double q) const {
  if (pitch_n_ == 0) return 0.0;
  long seen = 0;
  for (size_t b = 0; b < pitch_hist_.size(); ++b) {
    seen += pitch_hist_[b];
    if (seen >= q * pitch_n_) return (b + 1) * kPitchBinDeg;
  }
  return pitch_hist_.size() * kPitchBinDeg;
}

void Monitor::print_progress(double wall_s) const {
  const double t = sim_time_s();
  static const char* states[] = {"IDLE",       "PLANNING",     "DRIVING",
                                 "REPLANNING", "GOAL_REACHED", "NO_PATH"};
  const int st = have_status_ ? std::clamp<int>(status_.state, 0, 5) : 0;
  const int mat = have_truth_ ? truth_.material[0] : -1;
  std::printf(
      "[demo] t=%6.1fs (wall %5.1fs)  %-12s to goal %7.1f m  driven %7.1f m  terrain felt: %-7s "
      "filtered %-7s (true %-6s)  replans %d\n",
      t, wall_s, states[st], status_.distance_to_goal_m,
      have_truth_ ? truth_.distance_travelled_m : 0.0,
      windows_ ? last_terrain_.class_name.c_str() : "-",
      windows_ ? last_terrain_.filtered_class_name.c_str() : "-",
      mat >= 0 && mat < 3 ? kMaterialNames[mat] : "-", status_.n_replans);
  if (rejects_.total() > 0)
    std::printf("[demo] input messages rejected: %lld (summary.json input_rejects)\n",
                static_cast<long long>(rejects_.total()));
  std::fflush(stdout);
}

bool Monitor::finished() const {
  return have_status_ && (status_.state == planner_status_t::STATE_GOAL_REACHED ||
                          status_.state == planner_status_t::STATE_NO_PATH);
}

bool Monitor::reached() const {
  return have_status_ && status_.state == planner_status_t::STATE_GOAL_REACHED;
}

void Monitor::summary_run(JsonWriter& j, double wall_s, const std::string& end_reason) const {
  j.field("goal_reached", reached())
      .field("end_reason", end_reason)
      .field("planner_reason_detail", status_.reason_detail)
      .field("distance_travelled_m", have_truth_ ? truth_.distance_travelled_m : 0.0)
      .field("initial_distance_to_goal_m", initial_distance_)
      .field("final_distance_to_goal_m", status_.distance_to_goal_m)
      .field("sim_time_s", sim_time_s());
  if (wall_s >= 0) j.field("wall_time_s", wall_s);
  j.field("replans", status_.n_replans);
}

void Monitor::summary_terrain(JsonWriter& j) const {
  const double n = labelled_windows_;
  j.begin("terrain")
      .field("windows", windows_)
      .field("unknown", unknown_windows_)
      .field("labelled", labelled_windows_)
      .field("mixed_material_windows", mixed_windows_)
      .field("accuracy", n > 0 ? correct_ / n : 0.0)
      .field("filtered_accuracy", n > 0 ? filtered_correct_ / n : 0.0);
  j.begin("confusion");
  for (const auto& [k, v] : confusion_) j.field(k.c_str(), v);
  j.end().begin("unknown_reasons");
  for (const auto& [k, v] : reasons_) j.field(k.c_str(), v);
  j.end().end();
}

void Monitor::summary_suspension(JsonWriter& j) const {
  const double n = static_cast<double>(pitch_n_);
  j.begin("suspension")
      .field("messages", susp_msgs_)
      .field("ok_solves", pitch_n_)
      .field("pitch_error_mean_deg", n > 0 ? pitch_err_sum_ / n * 180 / M_PI : 0.0)
      .field("pitch_error_p50_deg", pitch_percentile(0.50))
      .field("pitch_error_p95_deg", pitch_percentile(0.95))
      .field("pitch_error_p99_deg", pitch_percentile(0.99))
      .field("pitch_error_max_deg", pitch_err_max_ * 180 / M_PI)
      .field("pitch_error_max_at_s", pitch_err_max_t_)
      .field("min_track_tension_n", n > 0 ? min_tension_ : 0.0)
      .field("mean_sigma_n", n > 0 ? sigma_sum_ / (2 * n) : 0.0)
      .field("low_tension_fraction", n > 0 ? low_tension_ / n : 0.0)
      .field("lost_contact_fraction", n > 0 ? lost_contact_ / n : 0.0)
      .end();
}

void Monitor::summary_localization(JsonWriter& j) const {
  j.begin("localization")
      .field("source", odo_msgs_ > 0 ? "odometry" : "sim")
      .field("poses_scored", loc_n_)
      .field("final_error_m", loc_final_)
      .field("drift_percent_of_distance", loc_dist_ > 0 ? 100 * loc_final_ / loc_dist_ : 0.0)
      .field("rmse_m", loc_n_ ? std::sqrt(loc_sum2_ / loc_n_) : 0.0)
      .field("max_error_m", loc_max_)
      .field("slip_rmse", slip_n_ ? std::sqrt(slip_sum2_ / slip_n_) : 0.0)
      .field("slip_samples", slip_n_)
      .field("hazards_raised", odo_hazards_)
      .field("encoder_only_final_error_m", enc_final_)
      .field("encoder_gyro_final_error_m", encgyro_final_)
      .end();
}

void Monitor::summary_processes(JsonWriter& j, double wall_s) const {
  static const char* kStates[] = {"starting", "ok", "degraded", "failed"};
  j.begin("processes");
  for (const auto& [name, h] : health_) {
    j.begin(name.c_str()).field("cpu_s", h.cpu_s);
    if (wall_s >= 0) j.field("cpu_percent", wall_s > 0 ? 100.0 * h.cpu_s / wall_s : 0.0);
    j.field("peak_rss_kb", h.max_rss_kb)
        .field("steps", h.steps)
        .field("overruns", h.overruns)
        .field("latency_p99_us", static_cast<int64_t>(h.latency_p99_us))
        .field("latency_max_us", static_cast<int64_t>(h.latency_max_us))
        .field("heap_allocs_in_steps", h.heap_allocs_in_steps)
        .field("state", kStates[std::clamp<int>(h.state, 0, 3)])
        .field("detail", h.detail)
        .end();
  }
  j.end();
}

void Monitor::summary_inputs(JsonWriter& j) const {
  j.begin("input_rejects").field("total", rejects_.total());
  for (const auto& [channel, counts] : rejects_.all()) {
    j.begin(channel.c_str());
    for (int r = 1; r < static_cast<int>(Reject::kCount); ++r)
      if (counts[r]) j.field(reject_name(static_cast<Reject>(r)), counts[r]);
    j.end();
  }
  j.end();
}

std::string Monitor::summary_json(double wall_s, const std::string& end_reason) const {
  JsonWriter j;
  summary_run(j, wall_s, end_reason);
  summary_feedback(j);
  summary_terrain(j);
  summary_suspension(j);
  summary_localization(j);
  summary_processes(j, wall_s);
  summary_inputs(j);
  return j.text();
}

void Monitor::write_summary(const std::string& dir, double wall_s,
                            const std::string& end_reason) const {
  const std::string text = summary_json(wall_s, end_reason);
  std::ofstream(dir + "/summary.json") << text;
  std::printf("\n[demo] ===== summary =====\n%s", text.c_str());
}

}  // namespace polibot::demo
