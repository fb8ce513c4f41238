// polibot-demo-monitor: watches a running stack over LCM, prints progress on the console (distance
// to goal, terrain felt vs the simulator's ground truth, replans), and when the planner reports
// GOAL_REACHED / NO_PATH (or the time limit passes) writes the summary (summary.json) and a report
// picture (report.png: map with material patches, planned and driven paths coloured by predicted
// terrain difficulty, KPI timelines). Exit code 0 when the goal was reached, 1 otherwise.
//
//   polibot-demo-monitor --dtm dtm.tif --materials materials.tif --out DIR [--timeout-sim S]
//                        [--timeout-wall S] [--lcm URL] [--lcm-log FILE]
// --lcm-log: read a finished run's LCM log (e.g. polibot-closedloop's) instead of live LCM; the
// summary then has no wall-clock fields, so the same log gives the same bytes.
#include <algorithm>
#include <array>
#include <chrono>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <lcm/lcm-cpp.hpp>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <polibot/health_t.hpp>
#include <polibot/odometry_state_t.hpp>
#include <polibot/pose_t.hpp>
#include <polibot/path_t.hpp>
#include <polibot/planner_status_t.hpp>
#include <polibot/sim_ground_truth_t.hpp>
#include <polibot/suspension_state_t.hpp>
#include <polibot/terrain_class_t.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "polibot/planner/dtm.hpp"
#include "polibot/planner/hapf.hpp"
#include "polibot/planner/planning_grid.hpp"

namespace {
// JSON has no NaN or infinity: a figure that could not be computed (e.g. no pose scored) is null.
// Replaces the stream's "nan", "-nan", "inf", "-inf" number tokens after ':' ',' or '['.
std::string json_non_finite_as_null(const std::string& in) {
  std::string out;
  out.reserve(in.size());
  for (size_t i = 0; i < in.size();) {
    const bool after_sep = !out.empty() && (out.back() == ' ' || out.back() == ':' ||
                                            out.back() == ',' || out.back() == '[');
    const size_t k = i + (in[i] == '-' ? 1 : 0);
    const bool word_ends = k + 3 >= in.size() || !std::isalnum(static_cast<unsigned char>(in[k + 3]));
    if (after_sep && word_ends && (in.compare(k, 3, "nan") == 0 || in.compare(k, 3, "inf") == 0)) {
      out += "null";
      i = k + 3;
      continue;
    }
    out += in[i++];
  }
  return out;
}


struct Sample {
  double t_s, x, y, dist_goal, pitch_pred, pitch_meas;
  int difficulty;  // predicted at that time (-1 unknown)
};

const char* kMaterialNames[] = {"paved", "gravel", "sand"};

class Monitor {
 public:
  void on_truth(const lcm::ReceiveBuffer*, const std::string&,
                const polibot::sim_ground_truth_t* m) {
    truth_ = *m;
    truth_ring_[truth_head_++ % kTruthRing] = {m->utime, m->pose.position_m[0], m->pose.position_m[1],
                                               m->distance_travelled_m,
                                               m->pose.angular_velocity_rad_s[2],
                                               {m->slip[0], m->slip[1]}};
    if (!have_truth_) {
      start_x_ = m->pose.position_m[0];
      start_y_ = m->pose.position_m[1];
    }
    have_truth_ = true;
    if (t0_ < 0) t0_ = m->utime;
    // Ground-truth material history for window labelling (both tracks on the same material).
    truth_hist_.push_back(
        {m->utime, m->material[0] == m->material[1] ? m->material[0] : (int8_t)-2});
    if (truth_hist_.size() > 4000)
      truth_hist_.erase(truth_hist_.begin(), truth_hist_.begin() + 1000);
    if (have_status_ && (samples_.empty() || m->utime - last_sample_ >= 200000)) {
      last_sample_ = m->utime;
      samples_.push_back({(m->utime - t0_) * 1e-6, m->pose.position_m[0], m->pose.position_m[1],
                          status_.distance_to_goal_m, susp_.pitch_predicted_rad, m->pose.rpy_rad[1],
                          last_difficulty_});
    }
  }
  // Localization score: POLIBOT_POSE (the estimator's, or the simulator's noisy one) against the
  // truth at the same time stamp; slips of POLIBOT_ODOMETRY against the truth on straight driving
  // (|r| < 0.05 rad/s, |u| > 0.05 m/s: there the simulator's slip 1 - v / u is Eqs. 3.70-3.71).
  void on_pose(const lcm::ReceiveBuffer*, const std::string&, const polibot::pose_t* m) {
    const TruthXY* t = truth_at(m->utime);
    if (!t) return;
    if (loc_d0_ < 0) loc_d0_ = t->dist;
    const double e = std::hypot(m->position_m[0] - t->x, m->position_m[1] - t->y);
    loc_sum2_ += e * e;
    loc_max_ = std::max(loc_max_, e);
    loc_final_ = e;
    loc_dist_ = t->dist - loc_d0_;
    ++loc_n_;
  }
  void on_odometry(const lcm::ReceiveBuffer*, const std::string&,
                   const polibot::odometry_state_t* m) {
    ++odo_msgs_;
    odo_hazards_ = m->hazard_raised;
    const TruthXY* t = truth_at(m->utime);
    if (!t || m->status == polibot::odometry_state_t::STATUS_INITIALIZING) return;
    enc_final_ = std::hypot(m->encoder_pose[0] - t->x, m->encoder_pose[1] - t->y);
    encgyro_final_ = std::hypot(m->encoder_gyro_pose[0] - t->x, m->encoder_gyro_pose[1] - t->y);
    if (std::abs(t->yaw_rate) >= 0.05) return;
    for (int s = 0; s < 2; ++s) {
      if (std::abs(m->track_speed_m_s[s]) < 0.05) continue;
      slip_sum2_ += (m->slip[s] - t->slip[s]) * (m->slip[s] - t->slip[s]);
      ++slip_n_;
    }
  }
  void on_terrain(const lcm::ReceiveBuffer*, const std::string&,
                  const polibot::terrain_class_t* m) {
    ++windows_;
    last_terrain_ = *m;
    last_difficulty_ = m->difficulty;
    if (m->class_id == polibot::terrain_class_t::CLASS_UNKNOWN) {
      ++unknown_windows_;
      reasons_[m->reason_detail.empty() ? std::to_string(m->reason) : m->reason_detail]++;
      return;
    }
    // Label: the material under both tracks during the whole window, if it is one material.
    int label = -1;
    bool mixed = false;
    for (const auto& h : truth_hist_) {
      if (h.first < m->window_start_utime || h.first > m->utime) continue;
      if (h.second < 0)
        mixed = true;
      else if (label < 0)
        label = h.second;
      else if (label != h.second)
        mixed = true;
    }
    if (label < 0 || mixed) {
      ++mixed_windows_;
      return;
    }
    ++labelled_windows_;
    const bool correct = m->class_name == kMaterialNames[label];
    correct_ += correct;
    // The temporal filter's decision (published next to the raw one), on the same windows.
    filtered_correct_ += m->filtered_class_name == kMaterialNames[label];
    confusion_[std::string(kMaterialNames[label]) + "->" + m->class_name]++;
  }
  void on_suspension(const lcm::ReceiveBuffer*, const std::string&,
                     const polibot::suspension_state_t* m) {
    susp_ = *m;
    ++susp_msgs_;
    if (m->status != polibot::suspension_state_t::STATUS_OK) return;
    const double err = std::fabs(m->pitch_predicted_rad - m->pitch_measured_rad);
    pitch_err_sum_ += err;
    if (err > pitch_err_max_) {
      pitch_err_max_ = err;
      pitch_err_max_t_ = t0_ >= 0 ? (m->utime - t0_) * 1e-6 : 0.0;
    }
    // Fixed 0.05 deg bins (the last one open-ended) for the percentiles: bounded memory.
    const int bin = static_cast<int>(err * 180 / M_PI / kPitchBinDeg);
    ++pitch_hist_[std::min(bin, static_cast<int>(pitch_hist_.size()) - 1)];
    ++pitch_n_;
    for (int s = 0; s < 2; ++s) {
      min_tension_ = std::min({min_tension_, m->side[s].tension_n[0], m->side[s].tension_n[1]});
      sigma_sum_ += m->side[s].sigma_n;
    }
    low_tension_ += m->low_tension_warning;
    lost_contact_ += m->lost_contact_warning;
  }
  void on_status(const lcm::ReceiveBuffer*, const std::string&,
                 const polibot::planner_status_t* m) {
    status_ = *m;
    have_status_ = true;
    if (initial_distance_ < 0 && m->distance_to_goal_m > 0)
      initial_distance_ = m->distance_to_goal_m;
  }
  void on_path(const lcm::ReceiveBuffer*, const std::string&, const polibot::path_t* m) {
    // The planner republishes its global path every second: keep only new paths (replans).
    const auto same = [&](const polibot::path_t& p) {
      return p.n_points == m->n_points && p.n_points > 0 &&
             p.x_m[p.n_points - 1] == m->x_m[m->n_points - 1] &&
             p.y_m[p.n_points - 1] == m->y_m[m->n_points - 1] && p.x_m[0] == m->x_m[0] &&
             p.y_m[0] == m->y_m[0];
    };
    if (global_paths_.empty() || !same(global_paths_.back())) global_paths_.push_back(*m);
    if (global_paths_.size() > 50) global_paths_.erase(global_paths_.begin());
  }
  void on_health(const lcm::ReceiveBuffer*, const std::string&, const polibot::health_t* m) {
    health_[m->process] = *m;
  }

  void print_progress(double wall_s) {
    const double t = have_truth_ ? (truth_.utime - t0_) * 1e-6 : 0;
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
    std::fflush(stdout);
  }
  bool finished() const {
    return have_status_ && (status_.state == polibot::planner_status_t::STATE_GOAL_REACHED ||
                            status_.state == polibot::planner_status_t::STATE_NO_PATH);
  }
  bool reached() const {
    return have_status_ && status_.state == polibot::planner_status_t::STATE_GOAL_REACHED;
  }
  double sim_time_s() const { return have_truth_ ? (truth_.utime - t0_) * 1e-6 : 0.0; }

  void write_summary(const std::string& dir, double wall_s, const std::string& end_reason) {
    const bool reached =
        have_status_ && status_.state == polibot::planner_status_t::STATE_GOAL_REACHED;
    std::ostringstream j;
    j.setf(std::ios::fixed);
    j.precision(4);
    j << "{\n  \"goal_reached\": " << (reached ? "true" : "false") << ",\n";
    j << "  \"end_reason\": \"" << end_reason << "\",\n";
    j << "  \"planner_reason_detail\": \"" << status_.reason_detail << "\",\n";
    j << "  \"distance_travelled_m\": " << (have_truth_ ? truth_.distance_travelled_m : 0.0)
      << ",\n";
    j << "  \"initial_distance_to_goal_m\": " << initial_distance_ << ",\n";
    j << "  \"final_distance_to_goal_m\": " << status_.distance_to_goal_m << ",\n";
    j << "  \"sim_time_s\": " << sim_time_s() << ",\n";
    if (wall_s >= 0) j << "  \"wall_time_s\": " << wall_s << ",\n";
    j << "  \"replans\": " << status_.n_replans << ",\n";
    j << "  \"terrain\": {\"windows\": " << windows_ << ", \"unknown\": " << unknown_windows_
      << ", \"labelled\": " << labelled_windows_
      << ", \"mixed_material_windows\": " << mixed_windows_
      << ", \"accuracy\": " << (labelled_windows_ ? double(correct_) / labelled_windows_ : 0.0)
      << ", \"filtered_accuracy\": "
      << (labelled_windows_ ? double(filtered_correct_) / labelled_windows_ : 0.0)
      << ", \"confusion\": {";
    bool first = true;
    for (const auto& [k, v] : confusion_) {
      j << (first ? "" : ", ") << "\"" << k << "\": " << v;
      first = false;
    }
    j << "}, \"unknown_reasons\": {";
    first = true;
    for (const auto& [k, v] : reasons_) {
      j << (first ? "" : ", ") << "\"" << k << "\": " << v;
      first = false;
    }
    j << "}},\n";
    j << "  \"suspension\": {\"messages\": " << susp_msgs_ << ", \"ok_solves\": " << pitch_n_
      << ", \"pitch_error_mean_deg\": " << (pitch_n_ ? pitch_err_sum_ / pitch_n_ * 180 / M_PI : 0.0)
      << ", \"pitch_error_p50_deg\": " << pitch_percentile(0.50)
      << ", \"pitch_error_p95_deg\": " << pitch_percentile(0.95)
      << ", \"pitch_error_p99_deg\": " << pitch_percentile(0.99)
      << ", \"pitch_error_max_deg\": " << pitch_err_max_ * 180 / M_PI
      << ", \"pitch_error_max_at_s\": " << pitch_err_max_t_
      << ", \"min_track_tension_n\": " << (pitch_n_ ? min_tension_ : 0.0)
      << ", \"mean_sigma_n\": " << (pitch_n_ ? sigma_sum_ / (2 * pitch_n_) : 0.0)
      << ", \"low_tension_fraction\": " << (pitch_n_ ? double(low_tension_) / pitch_n_ : 0.0)
      << ", \"lost_contact_fraction\": " << (pitch_n_ ? double(lost_contact_) / pitch_n_ : 0.0)
      << "},\n";
    const double loc_rmse = loc_n_ ? std::sqrt(loc_sum2_ / loc_n_) : 0.0;
    j << "  \"localization\": {\"source\": \"" << (odo_msgs_ > 0 ? "odometry" : "sim")
      << "\", \"poses_scored\": " << loc_n_ << ", \"final_error_m\": " << loc_final_
      << ", \"drift_percent_of_distance\": " << (loc_dist_ > 0 ? 100 * loc_final_ / loc_dist_ : 0.0)
      << ", \"rmse_m\": " << loc_rmse << ", \"max_error_m\": " << loc_max_
      << ", \"slip_rmse\": " << (slip_n_ ? std::sqrt(slip_sum2_ / slip_n_) : 0.0)
      << ", \"slip_samples\": " << slip_n_ << ", \"hazards_raised\": " << odo_hazards_
      << ", \"encoder_only_final_error_m\": " << enc_final_
      << ", \"encoder_gyro_final_error_m\": " << encgyro_final_ << "},\n";
    j << "  \"processes\": {";
    first = true;
    for (const auto& [name, h] : health_) {
      j << (first ? "\n" : ",\n") << "    \"" << name << "\": {\"cpu_s\": " << h.cpu_s;
      if (wall_s >= 0) j << ", \"cpu_percent\": " << (wall_s > 0 ? 100.0 * h.cpu_s / wall_s : 0.0);
      j << ", \"peak_rss_kb\": " << h.max_rss_kb << ", \"steps\": " << h.steps
        << ", \"overruns\": " << h.overruns << ", \"latency_p99_us\": " << h.latency_p99_us
        << ", \"latency_max_us\": " << h.latency_max_us
        << ", \"heap_allocs_in_steps\": " << h.heap_allocs_in_steps << "}";
      first = false;
    }
    j << "\n  }\n}\n";
    const std::string text = json_non_finite_as_null(j.str());
    std::ofstream(dir + "/summary.json") << text;
    std::printf("\n[demo] ===== summary =====\n%s", text.c_str());
  }

  // Right panel: the harmonic potential of the global plan from the start to the goal (the same
  // solver and obstacle rule as polibot-planner, default parameters), log-scaled, with obstacles.
  void draw_potential(cv::Mat& img, const polibot::planner::Dtm& dtm, int map_px, double scale,
                      double extent_y) {
    struct NoSinkage final : polibot::planner::SinkageModel {
      double sinkage_m(double, double, int) const override { return 0.0; }
    } no_sinkage;
    const auto grid = polibot::planner::make_planning_grid(dtm, 2, 20.0 * M_PI / 180.0);
    polibot::planner::GlobalPlanner gp(grid.rows, grid.cols);
    const double start[2] = {start_x_, start_y_}, goal[2] = {status_.goal_m[0], status_.goal_m[1]};
    polibot::planner::HapfParams hp;
    const auto plan = gp.plan(grid, start, goal, hp, no_sinkage);
    const auto& phi = gp.phi();
    if (phi.size() != static_cast<size_t>(grid.rows) * grid.cols) return;
    cv::Mat field(grid.rows, grid.cols, CV_8UC3);
    for (int r = 0; r < grid.rows; ++r)
      for (int c = 0; c < grid.cols; ++c) {
        const size_t i = grid.index(r, c);
        cv::Vec3b px(40, 40, 40);
        if (!grid.obstacle[i]) {
          // signed log scale keeps the structure visible far from the endpoints
          const double v = phi[i];
          const double t = 0.5 + 0.5 * std::copysign(std::log10(1 + std::fabs(v)) / 3.0, v);
          const int band = static_cast<int>(std::floor(t * 24)) % 2;  // iso-potential bands
          px = cv::Vec3b(static_cast<uint8_t>(255 * (1 - t)), static_cast<uint8_t>(90 + 40 * band),
                         static_cast<uint8_t>(255 * t));
        }
        field.at<cv::Vec3b>(grid.rows - 1 - r, c) = px;
      }
    cv::Mat resized;
    cv::resize(field, resized,
               cv::Size(int(dtm.width_m() * scale), int(dtm.height_extent_m() * scale)), 0, 0,
               cv::INTER_NEAREST);
    const int x0 = map_px + 10;
    resized.copyTo(img(cv::Rect(x0, 0, resized.cols, resized.rows)));
    auto to_px = [&](double x, double y) {
      return cv::Point(x0 + int(x * scale), int((extent_y - y) * scale));
    };
    for (const auto& cand : plan.candidates)
      for (size_t i = 1; i < cand.points.size(); ++i)
        cv::line(img, to_px(cand.points[i - 1][0], cand.points[i - 1][1]),
                 to_px(cand.points[i][0], cand.points[i][1]), cv::Scalar(255, 255, 255), 1);
    // The path the planner actually chose (its own cost weights), as it published it.
    if (!global_paths_.empty()) {
      const auto& p = global_paths_.front();
      for (int i = 1; i < p.n_points; ++i)
        cv::line(img, to_px(p.x_m[i - 1], p.y_m[i - 1]), to_px(p.x_m[i], p.y_m[i]),
                 cv::Scalar(0, 255, 0), 2);
    }
    cv::putText(img,
                "harmonic potential (log scale, red = start, blue = goal), candidate streamlines; "
                "green: planner's choice",
                cv::Point(x0 + 5, map_px + 15), cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0),
                1);
  }

  void write_report(const std::string& dir, const polibot::planner::Dtm* dtm) {
    const int map_px = 700;
    const int plot_h = 160;
    const int plot_w = 2 * map_px + 10;
    cv::Mat img(map_px + 3 * plot_h + 40, 2 * map_px + 10, CV_8UC3, cv::Scalar(255, 255, 255));
    double scale = 1.0, extent_x = 1, extent_y = 1;
    if (dtm && dtm->rows > 0) {
      extent_x = dtm->width_m();
      extent_y = dtm->height_extent_m();
      scale = map_px / std::max(extent_x, extent_y);
      // Hillshade tinted by material.
      cv::Mat map(dtm->rows, dtm->cols, CV_8UC3);
      const double res = dtm->resolution_m;
      for (int r = 0; r < dtm->rows; ++r)
        for (int c = 0; c < dtm->cols; ++c) {
          const int cr = std::min(r + 1, dtm->rows - 1), cc = std::min(c + 1, dtm->cols - 1);
          const double h = dtm->height_m[dtm->index(r, c)];
          double dzx = (dtm->height_m[dtm->index(r, cc)] - h) / res;
          double dzy = (dtm->height_m[dtm->index(cr, c)] - h) / res;
          if (!std::isfinite(dzx)) dzx = 0;
          if (!std::isfinite(dzy)) dzy = 0;
          const double shade = std::clamp(0.75 - 0.9 * (dzx + dzy), 0.2, 1.0);
          cv::Vec3d base(170, 170, 170);
          const int8_t m = dtm->material.empty() ? -1 : dtm->material[dtm->index(r, c)];
          if (m == 1) base = cv::Vec3d(120, 160, 200);  // gravel: tan (BGR)
          if (m == 2) base = cv::Vec3d(110, 200, 240);  // sand: yellow
          map.at<cv::Vec3b>(dtm->rows - 1 - r, c) =
              cv::Vec3b(base[0] * shade, base[1] * shade, base[2] * shade);
        }
      cv::Mat resized;
      cv::resize(map, resized, cv::Size(int(extent_x * scale), int(extent_y * scale)), 0, 0,
                 cv::INTER_AREA);
      resized.copyTo(img(cv::Rect(0, 0, resized.cols, resized.rows)));
    }
    auto to_px = [&](double x, double y) {
      return cv::Point(int(x * scale), int((extent_y - y) * scale));
    };
    if (!global_paths_.empty()) {
      for (size_t k = 0; k < global_paths_.size(); ++k) {
        const auto& p = global_paths_[k];
        const bool last = k + 1 == global_paths_.size();
        for (int i = 1; i < p.n_points; ++i)
          cv::line(img, to_px(p.x_m[i - 1], p.y_m[i - 1]), to_px(p.x_m[i], p.y_m[i]),
                   last ? cv::Scalar(200, 60, 0) : cv::Scalar(230, 180, 150), last ? 2 : 1);
      }
    }
    const cv::Scalar diff_colour[] = {cv::Scalar(0, 180, 0), cv::Scalar(0, 170, 255),
                                      cv::Scalar(0, 0, 230)};
    for (size_t i = 1; i < samples_.size(); ++i) {
      const int d = samples_[i].difficulty;
      cv::line(img, to_px(samples_[i - 1].x, samples_[i - 1].y),
               to_px(samples_[i].x, samples_[i].y),
               d >= 0 && d <= 2 ? diff_colour[d] : cv::Scalar(80, 80, 80), 3);
    }
    if (have_status_)
      cv::circle(img, to_px(status_.goal_m[0], status_.goal_m[1]), 7, cv::Scalar(200, 0, 200), 2);
    if (dtm && dtm->rows > 0 && have_status_) draw_potential(img, *dtm, map_px, scale, extent_y);
    cv::putText(
        img,
        "driven path: green low / orange medium / red high predicted difficulty; blue: planned",
        cv::Point(5, map_px + 15), cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0), 1);
    // KPI timelines.
    auto plot = [&](int row, const char* title, auto getter, auto getter2, double lo, double hi) {
      const int y0 = map_px + 30 + row * plot_h;
      cv::rectangle(img, cv::Rect(40, y0, plot_w - 50, plot_h - 30), cv::Scalar(0, 0, 0), 1);
      cv::putText(img, title, cv::Point(45, y0 + 12), cv::FONT_HERSHEY_SIMPLEX, 0.4,
                  cv::Scalar(0, 0, 0), 1);
      if (samples_.size() < 2) return;
      const double tmax = std::max(1.0, samples_.back().t_s);
      auto pt = [&](double t, double v) {
        return cv::Point(
            40 + int(t / tmax * (plot_w - 50)),
            y0 + plot_h - 30 - int(std::clamp((v - lo) / (hi - lo), 0.0, 1.0) * (plot_h - 30)));
      };
      for (size_t i = 1; i < samples_.size(); ++i) {
        cv::line(img, pt(samples_[i - 1].t_s, getter(samples_[i - 1])),
                 pt(samples_[i].t_s, getter(samples_[i])), cv::Scalar(200, 0, 0), 1);
        cv::line(img, pt(samples_[i - 1].t_s, getter2(samples_[i - 1])),
                 pt(samples_[i].t_s, getter2(samples_[i])), cv::Scalar(0, 0, 200), 1);
      }
      cv::putText(img, cv::format("%.0f s", tmax), cv::Point(plot_w - 50, y0 + plot_h - 15),
                  cv::FONT_HERSHEY_SIMPLEX, 0.35, cv::Scalar(0, 0, 0), 1);
    };
    double dmax = 1;
    for (const auto& s : samples_) dmax = std::max(dmax, s.dist_goal);
    plot(
        0, "distance to goal [m]", [](const Sample& s) { return s.dist_goal; },
        [](const Sample& s) { return s.dist_goal; }, 0.0, dmax);
    plot(
        1, "pitch [deg]: blue measured, red predicted by the suspension model",
        [](const Sample& s) { return s.pitch_meas * 180 / M_PI; },
        [](const Sample& s) { return s.pitch_pred * 180 / M_PI; }, -20.0, 20.0);
    plot(
        2, "predicted terrain difficulty (0 low, 1 medium, 2 high, -1 unknown)",
        [](const Sample& s) { return double(s.difficulty); },
        [](const Sample& s) { return double(s.difficulty); }, -1.0, 2.0);
    cv::imwrite(dir + "/report.png", img);
  }

 private:
  struct TruthXY {
    int64_t t;
    double x, y, dist, yaw_rate, slip[2];
  };
  const TruthXY* truth_at(int64_t utime) const {
    for (int i = 0; i < kTruthRing; ++i)
      if (truth_ring_[i].t == utime && utime > 0) return &truth_ring_[i];
    return nullptr;
  }
  static constexpr int kTruthRing = 64;
  TruthXY truth_ring_[kTruthRing] = {};
  int64_t truth_head_ = 0;
  double loc_d0_ = -1, loc_sum2_ = 0, loc_max_ = 0, loc_final_ = 0, loc_dist_ = 0;
  double slip_sum2_ = 0, enc_final_ = 0, encgyro_final_ = 0;
  int64_t loc_n_ = 0, slip_n_ = 0, odo_msgs_ = 0, odo_hazards_ = 0;
  polibot::sim_ground_truth_t truth_{};
  polibot::planner_status_t status_{};
  polibot::suspension_state_t susp_{};
  polibot::terrain_class_t last_terrain_{};
  bool have_truth_ = false, have_status_ = false;
  int64_t t0_ = -1, last_sample_ = 0;
  std::vector<std::pair<int64_t, int8_t>> truth_hist_;
  std::vector<Sample> samples_;
  std::vector<polibot::path_t> global_paths_;
  std::map<std::string, polibot::health_t> health_;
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
  std::array<long, 400>
      pitch_hist_{};  // |predicted - measured| pitch, 0.05 deg bins, last >= 19.95
  // Upper edge of the bin holding quantile q (deg).
  double pitch_percentile(double q) const {
    if (pitch_n_ == 0) return 0.0;
    long seen = 0;
    for (size_t b = 0; b < pitch_hist_.size(); ++b) {
      seen += pitch_hist_[b];
      if (seen >= q * pitch_n_) return (b + 1) * kPitchBinDeg;
    }
    return pitch_hist_.size() * kPitchBinDeg;
  }
};

// Typed subscription through the LCM C API (see docs/CONVENTIONS.md: the C++ wrapper trips UBSan).
template <class M,
          void (Monitor::*Handler)(const lcm::ReceiveBuffer*, const std::string&, const M*)>
void subscribe(lcm::LCM& lcm, const char* channel, Monitor* mon) {
  lcm_subscribe(
      lcm.getUnderlyingLCM(), channel,
      [](const lcm_recv_buf_t* rb, const char* ch, void* self) {
        M msg{};
        if (msg.decode(rb->data, 0, static_cast<int>(rb->data_size)) <= 0) return;
        (static_cast<Monitor*>(self)->*Handler)(nullptr, ch, &msg);
      },
      mon);
}

// Feeds a logged event to its handler (log mode).
template <class M,
          void (Monitor::*Handler)(const lcm::ReceiveBuffer*, const std::string&, const M*)>
bool dispatch(const lcm::LogEvent& ev, const char* channel, Monitor* mon) {
  if (ev.channel != channel) return false;
  M msg{};
  if (msg.decode(ev.data, 0, ev.datalen) > 0) (mon->*Handler)(nullptr, ev.channel, &msg);
  return true;
}

// Reads a whole LCM log; returns the end reason.
std::string read_log(const std::string& path, Monitor& mon, double timeout_sim) {
  lcm::LogFile log(path, "r");
  if (!log.good()) throw std::runtime_error("cannot read LCM log " + path);
  while (const lcm::LogEvent* ev = log.readNextEvent()) {
    dispatch<polibot::sim_ground_truth_t, &Monitor::on_truth>(*ev, "POLIBOT_SIM_TRUTH", &mon) ||
        dispatch<polibot::terrain_class_t, &Monitor::on_terrain>(*ev, "POLIBOT_TERRAIN", &mon) ||
        dispatch<polibot::suspension_state_t, &Monitor::on_suspension>(*ev, "POLIBOT_SUSPENSION",
                                                                       &mon) ||
        dispatch<polibot::planner_status_t, &Monitor::on_status>(*ev, "POLIBOT_PLANNER_STATUS",
                                                                 &mon) ||
        dispatch<polibot::path_t, &Monitor::on_path>(*ev, "POLIBOT_PATH_GLOBAL", &mon) ||
        dispatch<polibot::health_t, &Monitor::on_health>(*ev, "POLIBOT_HEALTH", &mon) ||
        dispatch<polibot::pose_t, &Monitor::on_pose>(*ev, "POLIBOT_POSE", &mon) ||
        dispatch<polibot::odometry_state_t, &Monitor::on_odometry>(*ev, "POLIBOT_ODOMETRY", &mon);
    if (mon.sim_time_s() > timeout_sim) return "simulated-time limit";
  }
  return mon.finished() ? "planner finished" : "simulated-time limit";
}

// Writes report.png (map when the DTM loads); exit code 0 when the goal was reached.
int write_picture(Monitor& mon, const std::string& out_dir, const std::string& dtm_path,
                  const std::string& materials_path) {
  std::unique_ptr<polibot::planner::Dtm> dtm;
  if (!dtm_path.empty()) {
    try {
      dtm = std::make_unique<polibot::planner::Dtm>(polibot::planner::load_dtm(dtm_path));
      if (!materials_path.empty()) polibot::planner::load_material_map(*dtm, materials_path);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "polibot-demo-monitor: %s (report without map)\n", e.what());
      dtm.reset();
    }
  }
  mon.write_report(out_dir, dtm.get());
  std::printf("[demo] wrote %s/summary.json and %s/report.png\n", out_dir.c_str(), out_dir.c_str());
  return mon.reached() ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  std::string dtm_path, materials_path, out_dir = ".", url = "udpm://239.255.76.67:7667?ttl=0";
  std::string log_path;
  double timeout_sim = 600, timeout_wall = 240;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string { return i + 1 < argc ? argv[++i] : ""; };
    if (a == "--dtm")
      dtm_path = next();
    else if (a == "--materials")
      materials_path = next();
    else if (a == "--out")
      out_dir = next();
    else if (a == "--lcm")
      url = next();
    else if (a == "--lcm-log")
      log_path = next();
    else if (a == "--timeout-sim")
      timeout_sim = std::atof(next().c_str());
    else if (a == "--timeout-wall")
      timeout_wall = std::atof(next().c_str());
    else {
      std::fprintf(stderr, "polibot-demo-monitor: unknown argument '%s'\n", a.c_str());
      return 2;
    }
  }
  std::filesystem::create_directories(out_dir);
  Monitor mon;
  if (!log_path.empty()) {
    try {
      const std::string end_reason = read_log(log_path, mon, timeout_sim);
      mon.write_summary(out_dir, -1.0, end_reason);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "polibot-demo-monitor: %s\n", e.what());
      return 2;
    }
    return write_picture(mon, out_dir, dtm_path, materials_path);
  }
  lcm::LCM lcm(url);
  if (!lcm.good()) {
    std::fprintf(stderr, "polibot-demo-monitor: cannot open LCM %s\n", url.c_str());
    return 2;
  }
  subscribe<polibot::sim_ground_truth_t, &Monitor::on_truth>(lcm, "POLIBOT_SIM_TRUTH", &mon);
  subscribe<polibot::terrain_class_t, &Monitor::on_terrain>(lcm, "POLIBOT_TERRAIN", &mon);
  subscribe<polibot::suspension_state_t, &Monitor::on_suspension>(lcm, "POLIBOT_SUSPENSION", &mon);
  subscribe<polibot::planner_status_t, &Monitor::on_status>(lcm, "POLIBOT_PLANNER_STATUS", &mon);
  subscribe<polibot::path_t, &Monitor::on_path>(lcm, "POLIBOT_PATH_GLOBAL", &mon);
  subscribe<polibot::health_t, &Monitor::on_health>(lcm, "POLIBOT_HEALTH", &mon);
  subscribe<polibot::pose_t, &Monitor::on_pose>(lcm, "POLIBOT_POSE", &mon);
  subscribe<polibot::odometry_state_t, &Monitor::on_odometry>(lcm, "POLIBOT_ODOMETRY", &mon);
  const auto start = std::chrono::steady_clock::now();
  auto wall = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };
  double next_print = 2.0;
  std::string end_reason = "timeout";
  double finished_at = -1;
  while (true) {
    lcm.handleTimeout(100);
    const double w = wall();
    if (w >= next_print) {
      mon.print_progress(w);
      next_print += 2.0;
    }
    if (mon.finished() && finished_at < 0) finished_at = w;
    if (finished_at >= 0 && w - finished_at > 1.5) {  // collect the last health reports
      end_reason = "planner finished";
      break;
    }
    if (mon.sim_time_s() > timeout_sim) {
      end_reason = "simulated-time limit";
      break;
    }
    if (w > timeout_wall) {
      end_reason = "wall-time limit";
      break;
    }
  }
  mon.print_progress(wall());
  mon.write_summary(out_dir, wall(), end_reason);
  return write_picture(mon, out_dir, dtm_path, materials_path);
}
