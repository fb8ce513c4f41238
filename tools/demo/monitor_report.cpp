// report.png of polibot-demo-monitor: map with material patches, planned and driven paths coloured
// by predicted terrain difficulty, the global plan's harmonic potential, KPI timelines.
#include <algorithm>
#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "monitor.hpp"
#include "polibot/planner/hapf.hpp"
#include "polibot/planner/planning_grid.hpp"

namespace polibot::demo {

struct Monitor::Frame {
  int map_px = 700;
  int plot_h = 160;
  int plot_w = 2 * 700 + 10;
  double scale = 1.0, extent_x = 1, extent_y = 1;
  // Clamped: a finite but huge coordinate must not overflow int.
  cv::Point to_px(double x, double y) const {
    return cv::Point(static_cast<int>(std::clamp(x * scale, -1e6, 1e6)),
                     static_cast<int>(std::clamp((extent_y - y) * scale, -1e6, 1e6)));
  }
};

// Left panel: hillshade tinted by material.
void Monitor::draw_map(cv::Mat& img, const maps::Dtm& dtm, const Frame& f) const {
  cv::Mat map(dtm.rows, dtm.cols, CV_8UC3);
  const double res = dtm.resolution_m;
  for (int r = 0; r < dtm.rows; ++r)
    for (int c = 0; c < dtm.cols; ++c) {
      const int cr = std::min(r + 1, dtm.rows - 1), cc = std::min(c + 1, dtm.cols - 1);
      const double h = dtm.height_m[dtm.index(r, c)];
      double dzx = (dtm.height_m[dtm.index(r, cc)] - h) / res;
      double dzy = (dtm.height_m[dtm.index(cr, c)] - h) / res;
      if (!std::isfinite(dzx)) dzx = 0;
      if (!std::isfinite(dzy)) dzy = 0;
      const double shade = std::clamp(0.75 - 0.9 * (dzx + dzy), 0.2, 1.0);
      cv::Vec3d base(170, 170, 170);
      const int8_t m = dtm.material.empty() ? -1 : dtm.material[dtm.index(r, c)];
      if (m == 1) base = cv::Vec3d(120, 160, 200);  // gravel: tan (BGR)
      if (m == 2) base = cv::Vec3d(110, 200, 240);  // sand: yellow
      map.at<cv::Vec3b>(dtm.rows - 1 - r, c) =
          cv::Vec3b(base[0] * shade, base[1] * shade, base[2] * shade);
    }
  cv::Mat resized;
  cv::resize(map, resized, cv::Size(int(f.extent_x * f.scale), int(f.extent_y * f.scale)), 0, 0,
             cv::INTER_AREA);
  resized.copyTo(img(cv::Rect(0, 0, resized.cols, resized.rows)));
}

// Planned paths (the last one bold), the driven path coloured by predicted difficulty, the goal.
void Monitor::draw_paths(cv::Mat& img, const Frame& f) const {
  for (size_t k = 0; k < global_paths_.size(); ++k) {
    const auto& p = global_paths_[k];
    const bool last = k + 1 == global_paths_.size();
    for (int i = 1; i < p.n_points; ++i)
      cv::line(img, f.to_px(p.x_m[i - 1], p.y_m[i - 1]), f.to_px(p.x_m[i], p.y_m[i]),
               last ? cv::Scalar(200, 60, 0) : cv::Scalar(230, 180, 150), last ? 2 : 1);
  }
  const cv::Scalar diff_colour[] = {cv::Scalar(0, 180, 0), cv::Scalar(0, 170, 255),
                                    cv::Scalar(0, 0, 230)};
  for (size_t i = 1; i < samples_.size(); ++i) {
    const int d = samples_[i].difficulty;
    cv::line(img, f.to_px(samples_[i - 1].x, samples_[i - 1].y),
             f.to_px(samples_[i].x, samples_[i].y),
             d >= 0 && d <= 2 ? diff_colour[d] : cv::Scalar(80, 80, 80), 3);
  }
  // The estimator's path (POLIBOT_POSE at the same samples), over the driven (true) one.
  for (size_t i = 1; i < samples_.size(); ++i)
    if (std::isfinite(samples_[i - 1].est_x) && std::isfinite(samples_[i].est_x))
      cv::line(img, f.to_px(samples_[i - 1].est_x, samples_[i - 1].est_y),
               f.to_px(samples_[i].est_x, samples_[i].est_y), cv::Scalar(255, 255, 0), 1);
  if (have_status_)
    cv::circle(img, f.to_px(status_.goal_m[0], status_.goal_m[1]), 7, cv::Scalar(200, 0, 200), 2);
  cv::putText(
      img, "driven path: green low / orange medium / red high predicted difficulty; blue: planned",
      cv::Point(5, f.map_px + 15), cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0), 1);
}

// Right panel: the harmonic potential of the global plan from the start to the goal (the same
// solver and obstacle rule as polibot-planner, default parameters), log-scaled, with obstacles.
void Monitor::draw_potential(cv::Mat& img, const maps::Dtm& dtm, const Frame& f) const {
  struct NoSinkage final : planner::SinkageModel {
    double sinkage_m(double, double, int) const override { return 0.0; }
  } no_sinkage;
  const auto grid = planner::make_planning_grid(dtm, 2, 20.0 * M_PI / 180.0);
  planner::GlobalPlanner gp(grid.rows, grid.cols);
  const double start[2] = {start_x_, start_y_}, goal[2] = {status_.goal_m[0], status_.goal_m[1]};
  planner::HapfParams hp;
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
             cv::Size(int(dtm.width_m() * f.scale), int(dtm.height_extent_m() * f.scale)), 0, 0,
             cv::INTER_NEAREST);
  const int x0 = f.map_px + 10;
  resized.copyTo(img(cv::Rect(x0, 0, resized.cols, resized.rows)));
  auto to_px = [&](double x, double y) {
    const cv::Point p = f.to_px(x, y);
    return cv::Point(x0 + p.x, p.y);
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
              cv::Point(x0 + 5, f.map_px + 15), cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0),
              1);
}

// KPI timelines under the map: distance to goal, pitch, predicted difficulty.
void Monitor::draw_timelines(cv::Mat& img, const Frame& f) const {
  auto plot = [&](int row, const char* title, auto getter, auto getter2, double lo, double hi) {
    const int y0 = f.map_px + 40 + row * f.plot_h;
    cv::rectangle(img, cv::Rect(40, y0, f.plot_w - 50, f.plot_h - 30), cv::Scalar(0, 0, 0), 1);
    cv::putText(img, title, cv::Point(45, y0 + 12), cv::FONT_HERSHEY_SIMPLEX, 0.4,
                cv::Scalar(0, 0, 0), 1);
    if (samples_.size() < 2) return;
    const double tmax = std::max(1.0, samples_.back().t_s);
    auto pt = [&](double t, double v) {
      const double u = std::isfinite(v) ? std::clamp((v - lo) / (hi - lo), 0.0, 1.0) : 0.0;
      return cv::Point(40 + int(t / tmax * (f.plot_w - 50)),
                       y0 + f.plot_h - 30 - int(u * (f.plot_h - 30)));
    };
    for (size_t i = 1; i < samples_.size(); ++i) {
      cv::line(img, pt(samples_[i - 1].t_s, getter(samples_[i - 1])),
               pt(samples_[i].t_s, getter(samples_[i])), cv::Scalar(200, 0, 0), 1);
      cv::line(img, pt(samples_[i - 1].t_s, getter2(samples_[i - 1])),
               pt(samples_[i].t_s, getter2(samples_[i])), cv::Scalar(0, 0, 200), 1);
    }
    cv::putText(img, cv::format("%.0f s", tmax), cv::Point(f.plot_w - 50, y0 + f.plot_h - 15),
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
  // Issue 12: the estimator's left-track slip against the simulator's 1 - v/u (the truth is
  // meaningless when the track barely turns: clipped to the plot's range).
  plot(
      3, "left track slip [-0.5, 1]: blue simulator truth, red polibot-odometry's estimate",
      [](const Sample& s) { return s.slip_true; }, [](const Sample& s) { return s.slip_est; },
      -0.5, 1.0);
}

// Felt terrain softer than the prior map (red rings), the first plan (magenta), numbered replans.
void Monitor::draw_feedback(cv::Mat& img, const maps::Dtm* dtm, const Frame& f) const {
  if (!global_paths_.empty()) {
    const auto& p = global_paths_.front();
    for (int i = 1; i < p.n_points; ++i)
      cv::line(img, f.to_px(p.x_m[i - 1], p.y_m[i - 1]), f.to_px(p.x_m[i], p.y_m[i]),
               cv::Scalar(200, 0, 200), 1);
  }
  for (const FeltPoint& fp : felt_) {
    int prior = -1;
    if (dtm && !dtm->material.empty() && fp.x >= 0 && fp.y >= 0 && fp.x < dtm->width_m() &&
        fp.y < dtm->height_extent_m())
      prior = dtm->material[dtm->index(static_cast<int>(fp.y / dtm->resolution_m),
                                       static_cast<int>(fp.x / dtm->resolution_m))];
    if (prior >= 0 && fp.material > prior)
      cv::circle(img, f.to_px(fp.x, fp.y), 5, cv::Scalar(0, 0, 255), 1);
  }
  for (size_t i = 0; i < replans_.size(); ++i) {
    const cv::Point q = f.to_px(replans_[i].x, replans_[i].y);
    cv::drawMarker(img, q, cv::Scalar(0, 0, 0), cv::MARKER_TILTED_CROSS, 12, 2);
    cv::putText(img, cv::format("R%zu", i + 1), q + cv::Point(6, -6), cv::FONT_HERSHEY_SIMPLEX,
                0.4, cv::Scalar(0, 0, 0), 1);
  }
  cv::putText(img,
              "magenta: first (prior) plan; red rings: felt softer than the map; black R#: "
              "replans; cyan: estimated (POLIBOT_POSE) path",
              cv::Point(5, f.map_px + 28), cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0), 1);
}

void Monitor::write_report(const std::string& dir, const maps::Dtm* dtm) const {
  Frame f;
  cv::Mat img(f.map_px + 4 * f.plot_h + 50, 2 * f.map_px + 10, CV_8UC3, cv::Scalar(255, 255, 255));
  const bool with_map = dtm && dtm->rows > 0;
  if (with_map) {
    f.extent_x = dtm->width_m();
    f.extent_y = dtm->height_extent_m();
    f.scale = f.map_px / std::max(f.extent_x, f.extent_y);
    draw_map(img, *dtm, f);
  }
  draw_paths(img, f);
  draw_feedback(img, dtm, f);
  if (with_map && have_status_) draw_potential(img, *dtm, f);
  draw_timelines(img, f);
  cv::imwrite(dir + "/report.png", img);
}

}  // namespace polibot::demo
