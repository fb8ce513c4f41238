// polibot-plan plan / bench (see plan_main.cpp for the command lines).
#include "plan_commands.hpp"

#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/geometric/planners/informedtrees/BITstar.h>
#include <ompl/geometric/planners/prm/PRMstar.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>
#include <time.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <numeric>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <stdexcept>

#include "polibot/core/realtime.hpp"
#include "polibot/core/resources.hpp"
#include "polibot/core/world.hpp"
#include "polibot/maps/dtm.hpp"
#include "polibot/maps/hard_maps.hpp"
#include "polibot/maps/movingai.hpp"
#include "polibot/planner/grid_search.hpp"
#include "polibot/planner/hapf.hpp"
#include "polibot/planner/path_shortening.hpp"
#include "polibot/planner/planner_node.hpp"
#include "polibot/planner/planning_grid.hpp"

namespace pp = polibot::planner;
namespace maps = polibot::maps;
namespace ob = ompl::base;
namespace og = ompl::geometric;

namespace polibot::plan_tool {
namespace {

double cpu_ms() {
  timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

std::string jnum(double v) {
  if (!std::isfinite(v)) return "null";
  char b[40];
  std::snprintf(b, sizeof b, "%.10g", v);
  return b;
}

// The planner process's own sinkage model: soil table, gravity and geometry from the installed
// world description (world.yaml in the config folder; not retyped).
std::unique_ptr<pp::SinkageModel> make_sinkage() {
  const polibot::core::World w = polibot::core::load_world(polibot::core::default_world_path());
  return pp::make_suspension_sinkage_model(pp::soil_table_from_world(w), w.gravity_m_s2,
                                           w.geometry_file);
}

// ---- pictures (Figs. 4.43-4.46 style) ----------------------------------------------------------
cv::Point to_px(const pp::PlanningGrid& g, double x, double y, int scale) {
  return cv::Point(static_cast<int>(x / g.resolution_m * scale),
                   static_cast<int>((g.rows - y / g.resolution_m) * scale));
}

const cv::Scalar kGreen(0, 160, 0), kRawBlue(220, 60, 0), kShortMagenta(200, 0, 200),
    kAllOrange(0, 140, 255);

// Obstacle map with material tint, scaled.
cv::Mat map_image(const pp::PlanningGrid& g, int scale) {
  cv::Mat img(g.rows, g.cols, CV_8UC3);
  for (int r = 0; r < g.rows; ++r)
    for (int c = 0; c < g.cols; ++c) {
      const size_t i = g.index(r, c);
      cv::Vec3b col(235, 235, 235);
      if (g.material[i] == maps::kMaterialSand) col = cv::Vec3b(140, 230, 250);
      if (g.material[i] == maps::kMaterialGravel) col = cv::Vec3b(200, 200, 200);
      if (g.obstacle[i]) col = cv::Vec3b(30, 30, 30);
      img.at<cv::Vec3b>(g.rows - 1 - r, c) = col;
    }
  cv::resize(img, img, cv::Size(), scale, scale, cv::INTER_NEAREST);
  return img;
}

void draw_poly(cv::Mat& img, const pp::PlanningGrid& g, int scale,
               const std::vector<std::array<double, 2>>& pts, cv::Scalar color, int w) {
  for (size_t i = 0; i + 1 < pts.size(); ++i)
    cv::line(img, to_px(g, pts[i][0], pts[i][1], scale),
             to_px(g, pts[i + 1][0], pts[i + 1][1], scale), color, w, cv::LINE_AA);
}

std::vector<std::array<double, 2>> grid_path_points(const pp::PlanningGrid& g,
                                                    const pp::GridPath& p) {
  std::vector<std::array<double, 2>> o;
  if (!p.found) return o;
  for (const auto& c : p.cells)
    o.push_back({(c[1] + 0.5) * g.resolution_m, (c[0] + 0.5) * g.resolution_m});
  return o;
}

// Top-left legend: optimal grid path, raw streamline, (n >= 3) the shortened path and (n >= 4)
// the all-candidates strict-clearance path (bench).
void draw_legend(cv::Mat& img, int n) {
  const char* names[4] = {"8-connected optimum", "HAPF streamline (raw)", "shortened",
                          "all candidates, own clearance"};
  const cv::Scalar cols[4] = {kGreen, kRawBlue, kShortMagenta, kAllOrange};
  cv::rectangle(img, cv::Rect(2, 4, 230, 16 * n + 4), cv::Scalar(255, 255, 255), cv::FILLED);
  for (int k = 0; k < n; ++k) {
    const int y = 14 + 16 * k;
    cv::line(img, cv::Point(6, y), cv::Point(26, y), cols[k], 2, cv::LINE_AA);
    cv::putText(img, names[k], cv::Point(32, y + 4), cv::FONT_HERSHEY_SIMPLEX, 0.4,
                cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  }
}

void draw_pictures(const std::string& prefix, const pp::PlanningGrid& g,
                   const pp::GlobalPlanner& planner, const pp::GlobalPlan& plan,
                   const pp::GridPath* optimal) {
  const int scale = std::max(1, 800 / std::max(g.rows, g.cols));
  // Potential field, sign-preserving log scale so the far field stays visible.
  cv::Mat v(g.rows, g.cols, CV_8U);
  const auto& phi = planner.phi();
  const bool have = planner.rows() == g.rows && planner.cols() == g.cols;
  for (int r = 0; r < g.rows; ++r)
    for (int c = 0; c < g.cols; ++c) {
      const double p = have ? phi[g.index(r, c)] : 0.0;
      const double t = std::copysign(std::log1p(std::fabs(p)), p) / std::log1p(1e3);  // -1..1
      v.at<uint8_t>(g.rows - 1 - r, c) =
          static_cast<uint8_t>(std::clamp(127.5 + 127.5 * t, 0.0, 255.0));
    }
  cv::Mat field;
  cv::applyColorMap(v, field, cv::COLORMAP_JET);
  for (int r = 0; r < g.rows; ++r)
    for (int c = 0; c < g.cols; ++c)
      if (g.obstacle[g.index(r, c)]) field.at<cv::Vec3b>(g.rows - 1 - r, c) = cv::Vec3b(0, 0, 0);
  cv::resize(field, field, cv::Size(), scale, scale, cv::INTER_NEAREST);
  // Iso-potential lines.
  cv::Mat vs;
  cv::resize(v, vs, cv::Size(), scale, scale, cv::INTER_NEAREST);
  for (int level = 8; level < 256; level += 16) {
    cv::Mat mask = (vs >= level);
    std::vector<std::vector<cv::Point>> contours;
    cv::findContours(mask, contours, cv::RETR_LIST, cv::CHAIN_APPROX_SIMPLE);
    cv::drawContours(field, contours, -1, cv::Scalar(40, 40, 40), 1);
  }
  cv::imwrite(prefix + "_field.png", field);
  // Obstacle map with material tint, candidates red, best (raw streamline) blue, its shortened
  // path magenta, optimal grid path green.
  cv::Mat img = map_image(g, scale);
  if (optimal && optimal->found) draw_poly(img, g, scale, grid_path_points(g, *optimal), kGreen, 1);
  for (size_t k = 0; k < plan.candidates.size(); ++k)
    if (plan.candidates[k].reached_goal && static_cast<int>(k) != plan.best)
      draw_poly(img, g, scale, plan.candidates[k].points, cv::Scalar(0, 0, 220), 1);
  if (const auto* b = plan.best_path()) {
    draw_poly(img, g, scale, b->points, kRawBlue, 2);
    draw_poly(img, g, scale, plan.shortened, kShortMagenta, 2);
    cv::circle(img, to_px(g, b->points.front()[0], b->points.front()[1], scale), 4,
               cv::Scalar(0, 200, 0), -1);
    cv::circle(img, to_px(g, b->points.back()[0], b->points.back()[1], scale), 4,
               cv::Scalar(0, 0, 255), -1);
  }
  draw_legend(img, plan.shortened.empty() ? 2 : 3);
  cv::imwrite(prefix + "_paths.png", img);
}

// One picture of a bench map: every query's optimal grid path (green), raw HAPF streamline (blue)
// and shortened path (magenta); the all-candidates strict-clearance path (orange).
struct BenchDrawing {
  std::vector<std::array<double, 2>> optimal, raw, shortened, all;
};
void draw_bench_picture(const std::string& path, const pp::PlanningGrid& g,
                        const std::vector<BenchDrawing>& runs) {
  const int scale = std::max(1, 800 / std::max(g.rows, g.cols));
  cv::Mat img = map_image(g, scale);
  for (const auto& r : runs) draw_poly(img, g, scale, r.optimal, kGreen, 1);
  for (const auto& r : runs) draw_poly(img, g, scale, r.raw, kRawBlue, 2);
  for (const auto& r : runs) draw_poly(img, g, scale, r.shortened, kShortMagenta, 2);
  for (const auto& r : runs) draw_poly(img, g, scale, r.all, kAllOrange, 1);
  for (const auto& r : runs)
    if (!r.raw.empty()) {
      cv::circle(img, to_px(g, r.raw.front()[0], r.raw.front()[1], scale), 4, cv::Scalar(0, 200, 0),
                 -1);
      cv::circle(img, to_px(g, r.raw.back()[0], r.raw.back()[1], scale), 4, cv::Scalar(0, 0, 255),
                 -1);
    }
  draw_legend(img, 4);
  cv::imwrite(path, img);
}

// ---- OMPL baselines ---------------------------------------------------------------------------
struct BaselineResult {
  bool solved = false;
  double length_cells = 0, min_clearance_cells = 0, cpu_ms = 0;
  std::vector<std::array<double, 2>> pts;  // cell units
};

BaselineResult run_ompl(const std::string& name, const pp::PlanningGrid& g, double sx, double sy,
                        double gx, double gy, double budget_s, double min_clear) {
  auto space = std::make_shared<ob::RealVectorStateSpace>(2);
  ob::RealVectorBounds b(2);
  b.setLow(0, 0);
  b.setHigh(0, g.cols);
  b.setLow(1, 0);
  b.setHigh(1, g.rows);
  space->setBounds(b);
  og::SimpleSetup ss(space);
  // Same constraint as the HAPF streamlines: >= min_clear cells from obstacle centres.
  ss.setStateValidityChecker([&g, min_clear](const ob::State* s) {
    const auto* v = s->as<ob::RealVectorStateSpace::StateType>();
    const double x = v->values[0], y = v->values[1];
    if (g.blocked(static_cast<int>(std::floor(y)), static_cast<int>(std::floor(x)))) return false;
    return g.clearance_at(x, y, min_clear) >= min_clear - 1e-9;
  });
  ss.getSpaceInformation()->setStateValidityCheckingResolution(0.25 / std::max(g.rows, g.cols));
  ob::ScopedState<> start(space), goal(space);
  start[0] = sx;
  start[1] = sy;
  goal[0] = gx;
  goal[1] = gy;
  ss.setStartAndGoalStates(start, goal, 0.5);
  auto obj = std::make_shared<ob::PathLengthOptimizationObjective>(ss.getSpaceInformation());
  ss.setOptimizationObjective(obj);
  if (name == "rrt_star")
    ss.setPlanner(std::make_shared<og::RRTstar>(ss.getSpaceInformation()));
  else if (name == "prm_star")
    ss.setPlanner(std::make_shared<og::PRMstar>(ss.getSpaceInformation()));
  else
    ss.setPlanner(std::make_shared<og::BITstar>(ss.getSpaceInformation()));
  BaselineResult r;
  const double t0 = cpu_ms();
  const ob::PlannerStatus st = ss.solve(budget_s);
  r.cpu_ms = cpu_ms() - t0;
  if (st == ob::PlannerStatus::EXACT_SOLUTION) {
    r.solved = true;
    og::PathGeometric p = ss.getSolutionPath();
    r.length_cells = p.length();
    p.interpolate(static_cast<unsigned>(std::ceil(p.length() / 0.25)) + 2);
    r.min_clearance_cells = 1e9;
    for (size_t i = 0; i < p.getStateCount(); ++i) {
      const auto* v = p.getState(i)->as<ob::RealVectorStateSpace::StateType>();
      r.pts.push_back({v->values[0], v->values[1]});
      r.min_clearance_cells =
          std::min(r.min_clearance_cells, g.clearance_at(v->values[0], v->values[1], 1e6));
    }
  }
  return r;
}

double median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

// Phase lines on stderr once the command has run for more than `after_s` of CPU (1 s; a multi-
// million-cell DTM): what is done, and the process's peak memory so far per planning-grid cell;
// inside the plan (the planner's ProgressHook: backbone, multigrid setup, PCG iterations, the
// direct fallback, streamlines, shortening) at most one line per second of CPU.
struct Progress {
  double t0 = cpu_ms();
  double after_s = 1.0;  // --progress-after S
  double last_s = -1e9;  // CPU time of the last line from inside the plan
  long cells = 0;        // planning-grid cells (memory per cell)
  void phase(const char* what, long n_cells) {
    cells = n_cells;
    const double s = (cpu_ms() - t0) * 1e-3;
    if (s < after_s) return;
    const double kb = static_cast<double>(polibot::core::process_max_rss_kb());
    std::fprintf(
        stderr,
        "polibot-plan: %s after %.1f s CPU; peak memory %.0f MB (%.0f B per cell, %ld cells)\n",
        what, s, kb / 1024.0, cells > 0 ? kb * 1024.0 / static_cast<double>(cells) : 0.0, cells);
  }
  static void hook(void* user, const char* phase, int step, int of, double value) {
    Progress& p = *static_cast<Progress*>(user);
    const double s = (cpu_ms() - p.t0) * 1e-3;
    if (s < p.after_s || s - p.last_s < 1.0) return;
    p.last_s = s;
    char what[96];
    if (std::strcmp(phase, "PCG") == 0)
      std::snprintf(what, sizeof what, "planning: PCG iteration %d of at most %d, residual %.2e",
                    step, of, value);
    else if (of > 0)
      std::snprintf(what, sizeof what, "planning: %s %d of %d", phase, step, of);
    else
      std::snprintf(what, sizeof what, "planning: %s", phase);
    p.phase(what, p.cells);
  }
};

}  // namespace

int cmd_plan(const Args& args) {
  args.only({"map", "dem", "start", "goal", "json", "png", "no-shorten", "materials", "pixel-size",
             "png-scale", "downsample", "alpha", "headings", "weights", "progress-after"});
  Progress progress;
  progress.after_s = args.num("progress-after", 1.0);
  if (!(progress.after_s >= 0)) throw std::runtime_error("--progress-after must be >= 0 s");
  const bool movingai = args.has("map");
  if (movingai == args.has("dem"))
    throw std::runtime_error("give exactly one of --dem FILE or --map FILE");
  pp::PlanningGrid grid;
  maps::MovingAiMap mai;
  if (movingai) {
    mai = maps::load_movingai_map(args.str("map"));
    grid = pp::make_planning_grid(maps::to_planner_grid(mai), mai.height, mai.width, 1.0);
  } else {
    maps::DtmLoadOptions o;
    o.pixel_size_m = args.num("pixel-size", 1.0);
    o.png_scale_m = args.num("png-scale", 0.001);
    maps::Dtm d = maps::load_dtm(args.str("dem"), o);
    if (args.has("materials")) maps::load_material_map(d, args.str("materials"));
    progress.phase("DEM loaded", static_cast<long>(d.rows) * d.cols);
    grid = pp::make_planning_grid(d, static_cast<int>(args.num("downsample", 1)),
                                  args.num("alpha", 20.0) * M_PI / 180.0);
  }
  const long cells = static_cast<long>(grid.rows) * grid.cols;
  progress.phase("planning grid built", cells);
  const auto s = args.nums("start", 2), gl = args.nums("goal", 2);
  double start[2] = {s[0], s[1]}, goal[2] = {gl[0], gl[1]};
  if (movingai) {  // MovingAI cell indices (x right, y down) -> map metres at the cell centre
    maps::from_movingai_point(mai, s[0] + 0.5, s[1] + 0.5, 1.0, &start[0], &start[1]);
    maps::from_movingai_point(mai, gl[0] + 0.5, gl[1] + 0.5, 1.0, &goal[0], &goal[1]);
  }
  pp::HapfParams hp;
  hp.n_headings = static_cast<int>(args.num("headings", 12));
  hp.shorten.enabled = !args.has("no-shorten");  // the tool shows both paths (planner default: off)
  if (args.has("weights")) {
    const auto w = args.nums("weights", 4);
    for (int k = 0; k < 4; ++k) hp.weights[k] = w[k];
  }
  hp.solver.progress = {&Progress::hook, &progress};
  auto sink = make_sinkage();
  pp::GlobalPlanner planner(grid.rows, grid.cols);
  const double t0 = cpu_ms();
  const pp::GlobalPlan plan = planner.plan(grid, start, goal, hp, *sink);
  const double ms = cpu_ms() - t0;
  progress.phase("planned", cells);
  const long rss_kb = polibot::core::process_max_rss_kb();
  auto out_pt = [&](const std::array<double, 2>& p) {
    double x = p[0], y = p[1];
    if (movingai) maps::to_movingai_point(mai, p[0], p[1], 1.0, &x, &y);
    return "[" + jnum(x) + ", " + jnum(y) + "]";
  };
  std::ostringstream js;
  js << "{\n  \"status\": \"" << pp::plan_status_name(plan.status) << "\",\n  \"detail\": \""
     << plan.detail << "\",\n  \"frame\": \""
     << (movingai ? "movingai_cells_y_down" : "map_m_lower_left") << "\",\n";
  js << "  \"cells\": " << cells << ", \"peak_rss_kb\": " << rss_kb << ", \"bytes_per_cell\": "
     << jnum(cells > 0 ? 1024.0 * static_cast<double>(rss_kb) / static_cast<double>(cells) : NAN)
     << ",\n";
  const auto* best = plan.best_path();
  js << "  \"path\": [";
  if (best)
    for (size_t i = 0; i < best->points.size(); ++i)
      js << (i ? ", " : "") << out_pt(best->points[i]);
  js << "],\n";
  js << "  \"shortened_path\": [";
  for (size_t i = 0; i < plan.shortened.size(); ++i)
    js << (i ? ", " : "") << out_pt(plan.shortened[i]);
  js << "],\n";
  const pp::ShortenStats& ss = plan.shorten_stats;
  js << "  \"shorten\": {\"enabled\": " << (hp.shorten.enabled ? "true" : "false")
     << ", \"status\": \"" << pp::shorten_status_name(ss.status)
     << "\", \"length_in_m\": " << jnum(ss.length_in_m)
     << ", \"length_out_m\": " << jnum(ss.length_out_m)
     << ", \"min_clearance_in_cells\": " << jnum(ss.clearance_in_cells)
     << ", \"min_clearance_out_cells\": " << jnum(ss.clearance_out_cells)
     << ", \"vertices\": " << ss.vertices << "},\n";
  js << "  \"shortened_length_m\": "
     << jnum(plan.shortened.empty() ? NAN : plan.shortened_metrics.length_m) << ",\n";
  js << "  \"shortened_min_clearance_m\": "
     << jnum(plan.shortened.empty() ? NAN : plan.shortened_metrics.min_clearance_m) << ",\n";
  js << "  \"length_m\": " << jnum(best ? best->metrics.length_m : NAN) << ",\n";
  js << "  \"min_clearance_m\": " << jnum(best ? best->metrics.min_clearance_m : NAN) << ",\n";
  js << "  \"costs\": {\"c1\": " << jnum(best ? best->c[0] : NAN)
     << ", \"c2\": " << jnum(best ? best->c[1] : NAN)
     << ", \"c3\": " << jnum(best ? best->c[2] : NAN)
     << ", \"c4\": " << jnum(best ? best->c[3] : NAN)
     << ", \"total\": " << jnum(best ? best->total : NAN)
     << ", \"mean_slope\": " << jnum(best ? best->metrics.mean_slope : NAN)
     << ", \"mean_sinkage_m\": " << jnum(best ? best->metrics.mean_sinkage_m : NAN) << "},\n";
  js << "  \"best_index\": " << plan.best << ",\n  \"candidates\": [\n";
  for (size_t k = 0; k < plan.candidates.size(); ++k) {
    const auto& c = plan.candidates[k];
    js << "    {\"number\": " << k + 1 << ", \"heading_deg\": " << jnum(c.heading_rad * 180 / M_PI)
       << ", \"reached_goal\": " << (c.reached_goal ? "true" : "false")
       << ", \"duplicate\": " << (c.duplicate ? "true" : "false") << ", \"c1\": " << jnum(c.c[0])
       << ", \"c2\": " << jnum(c.c[1]) << ", \"c3\": " << jnum(c.c[2])
       << ", \"c4\": " << jnum(c.c[3]) << ", \"total\": " << jnum(c.total)
       << ", \"length_m\": " << jnum(c.metrics.length_m)
       << ", \"min_clearance_m\": " << jnum(c.metrics.min_clearance_m)
       << ", \"mean_slope\": " << jnum(c.metrics.mean_slope)
       << ", \"mean_sinkage_m\": " << jnum(c.metrics.mean_sinkage_m) << "}"
       << (k + 1 < plan.candidates.size() ? ",\n" : "\n");
  }
  js << "  ],\n  \"solve\": {\"iterations\": " << plan.solve.iterations
     << ", \"relative_residual\": " << jnum(plan.solve.relative_residual)
     << ", \"levels\": " << plan.solve.levels << "},\n";
  js << "  \"grid\": {\"rows\": " << grid.rows << ", \"cols\": " << grid.cols
     << ", \"resolution_m\": " << jnum(grid.resolution_m) << "},\n  \"cpu_ms\": " << jnum(ms)
     << "\n}\n";
  write_text_file(args.str("json"), js.str());
  // Table like Table 4.18.
  std::printf("status %s %s\n", pp::plan_status_name(plan.status), plan.detail.c_str());
  if (best) {
    std::printf("Path  C1        C2        C3        C4        Total\n");
    for (size_t k = 0; k < plan.candidates.size(); ++k) {
      const auto& c = plan.candidates[k];
      if (!c.reached_goal) {
        std::printf("%-5zu (no path from this heading)\n", k + 1);
        continue;
      }
      std::printf("%-5zu %-9.5g %-9.5g %-9.5g %-9.5g %-9.5g%s\n", k + 1, c.c[0], c.c[1], c.c[2],
                  c.c[3], c.total, static_cast<int>(k) == plan.best ? "  <- best" : "");
    }
    std::printf(
        "best: length %.2f m, min clearance %.2f m, mean slope %.4f, mean sinkage %.3g m, cpu %.1f "
        "ms\n",
        best->metrics.length_m, best->metrics.min_clearance_m, best->metrics.mean_slope,
        best->metrics.mean_sinkage_m, ms);
    if (!plan.shortened.empty())
      std::printf(
          "shortened: length %.2f m (%.4f of the raw streamline), min clearance %.3f "
          "cells (raw %.3f), %d corners\n",
          plan.shortened_metrics.length_m,
          plan.shortened_metrics.length_m / std::max(1e-12, best->metrics.length_m),
          plan.shorten_stats.clearance_out_cells, plan.shorten_stats.clearance_in_cells,
          plan.shorten_stats.vertices);
    else
      std::printf("shortened: none (%s)\n", hp.shorten.enabled
                                                ? pp::shorten_status_name(plan.shorten_stats.status)
                                                : "hapf.shorten off");
  }
  if (args.has("png")) {
    pp::GridPath opt;
    if (plan.status == pp::PlanStatus::kOk)
      opt = pp::dijkstra_8(grid.obstacle, grid.rows, grid.cols, grid.row_of(start[1]),
                           grid.col_of(start[0]), grid.row_of(goal[1]), grid.col_of(goal[0]));
    draw_pictures(args.str("png"), grid, planner, plan, &opt);
  }
  return plan.status == pp::PlanStatus::kOk ? 0 : 3;
}

// The bench map: a MovingAI .map with its .scen, or a generated hard map (issue 20) with seeded
// random queries.
struct BenchSetup {
  pp::PlanningGrid grid;
  std::string name, scen_name;
  std::vector<std::array<int, 4>> queries;  // {sr, sc, gr, gc} planner cells
};

BenchSetup bench_setup(const Args& args) {
  BenchSetup b;
  const int n_queries = static_cast<int>(args.num("queries", 40));
  const uint64_t seed = static_cast<uint64_t>(args.num("seed", 1));
  if (args.has("random") || args.has("maze")) {
    const bool maze = args.has("maze");
    const int n = static_cast<int>(args.num(maze ? "maze" : "random", 0, true));
    if (n < 3 || n > 8192) throw std::runtime_error("--random/--maze N: N in 3..8192");
    const double density = args.num("density", 0.4);
    const auto obs =
        maze ? maps::maze_map(n, n, seed) : maps::random_obstacle_map(n, n, density, seed);
    b.grid = pp::make_planning_grid(obs, n, n, 1.0);
    char nm[96];
    if (maze)
      std::snprintf(nm, sizeof nm, "maze%d-seed%llu", n, static_cast<unsigned long long>(seed));
    else
      std::snprintf(nm, sizeof nm, "random%d-%.0f%%-seed%llu", n, density * 100,
                    static_cast<unsigned long long>(seed));
    b.name = nm;
    b.scen_name = "random queries, seed " + std::to_string(seed + 1000);
    b.queries = maps::random_queries(obs, n, n, n_queries, seed + 1000);
    return b;
  }
  const std::string map_path = args.str("map");
  std::string scen_path = args.has("scen") ? args.str("scen") : "";
  if (scen_path.empty()) {
    scen_path = map_path.substr(0, map_path.size() - 4) + ".scen";
    if (!std::filesystem::exists(scen_path))
      throw std::runtime_error("no --scen given and no " + scen_path);
  }
  const maps::MovingAiMap mai = maps::load_movingai_map(map_path);
  b.grid = pp::make_planning_grid(maps::to_planner_grid(mai), mai.height, mai.width, 1.0);
  b.name = map_path;
  b.scen_name = scen_path;
  const int max_scen = static_cast<int>(args.num("max-scenarios", 1e9));
  for (const auto& s : maps::load_movingai_scen(scen_path)) {
    if (static_cast<int>(b.queries.size()) >= max_scen) break;
    double st[2], gl[2];
    maps::from_movingai_point(mai, s.start_x + 0.5, s.start_y + 0.5, 1.0, &st[0], &st[1]);
    maps::from_movingai_point(mai, s.goal_x + 0.5, s.goal_y + 0.5, 1.0, &gl[0], &gl[1]);
    b.queries.push_back(
        {b.grid.row_of(st[1]), b.grid.col_of(st[0]), b.grid.row_of(gl[1]), b.grid.col_of(gl[0])});
  }
  return b;
}

int cmd_bench(const Args& args) {
  args.only({"map", "scen", "random", "maze", "density", "queries", "seed", "max-scenarios", "json",
             "budget", "png", "no-ompl", "verbose"});
  const double budget = args.num("budget", 0.5);
  const bool with_ompl = !args.has("no-ompl");
  ompl::msg::setLogLevel(ompl::msg::LOG_ERROR);
  static bool seeded = false;  // OMPL accepts one seed per process, before any sampling
  if (!seeded) {
    ompl::RNG::setSeed(static_cast<std::uint_fast32_t>(args.num("seed", 1)));
    seeded = true;
  }
  const BenchSetup setup = bench_setup(args);
  const pp::PlanningGrid& g = setup.grid;
  const std::string& map_path = setup.name;
  const std::string& scen_path = setup.scen_name;
  auto sink = make_sinkage();
  pp::GlobalPlanner planner(g.rows, g.cols);
  pp::HapfParams hp;
  // The raw plan is timed alone; the planner's own last phase (the same PathShortener) is run and
  // timed separately below, so that both paths and both times are reported.
  const pp::ShortenParams shorten_params = hp.shorten;
  hp.shorten.enabled = false;
  pp::PathShortener shortener;
  // The strict reading of issue 13 item 4 as the planner runs it: every candidate shortened,
  // each never below its own streamline's smallest clearance, the choice by cost among them.
  pp::HapfParams hp_all = hp;
  hp_all.shorten = shorten_params;
  hp_all.shorten.enabled = true;
  hp_all.shorten.keep_streamline_min_clearance = true;
  hp_all.shorten.all_candidates = true;
  pp::GlobalPlan plan_all;
  const pp::TraversabilityRule rule{hp.min_clearance_cells};
  // Issue 13 item 4: raw vs shortened per query (clearance check, the shortener's own CPU).
  struct ShortenAcc {
    int n = 0, ok = 0, clearance_ok = 0, rule_ok = 0, keep_clearance_ok = 0, all_ok = 0,
        all_clearance_ok = 0;
    std::vector<double> cpu, in_over_out, margin;
  } sh;
  std::vector<BenchDrawing> drawings;
  struct Acc {
    int n = 0, solved = 0, correct = 0;
    std::vector<double> ratio, cpu, clear;
  };
  std::map<std::string, Acc> acc;
  std::map<std::string, int> methods;
  int n_solvable = 0;
  std::vector<double> hapf_wu;
  std::ostringstream rows;
  int count = 0;
  for (const auto& q : setup.queries) {
    ++count;
    const double st[2] = {(q[1] + 0.5) * g.resolution_m, (q[0] + 0.5) * g.resolution_m};
    const double gl[2] = {(q[3] + 0.5) * g.resolution_m, (q[2] + 0.5) * g.resolution_m};
    // Optimal grid path first (the reference length), under the same traversability rule.
    double t0 = cpu_ms();
    const auto opt = pp::grid_shortest_path(g, rule, q[0], q[1], q[2], q[3]);
    const double opt_ms = cpu_ms() - t0;
    const bool solvable = opt.found;  // "solvable" = under the rule, for every planner
    n_solvable += solvable;
    const double ref = opt.found ? opt.length_cells : NAN;
    // success: a path on a solvable query, a detected NO_PATH on an unsolvable one (sampling
    // planners cannot detect infeasibility: running out of budget is not a success).
    auto record = [&](const std::string& n, bool solved, double len, double clear, double ms,
                      bool detects_no_path = true, const char* method = nullptr) {
      Acc& a = acc[n];
      ++a.n;
      a.solved += solved;
      a.correct += solvable ? solved : (!solved && detects_no_path);
      if (solved && opt.found) a.ratio.push_back(len / ref);
      if (solved) a.clear.push_back(clear);
      a.cpu.push_back(ms);
      rows << "    {\"scenario\": " << count - 1 << ", \"planner\": \"" << n
           << "\", \"solvable\": " << (solvable ? "true" : "false")
           << ", \"solved\": " << (solved ? "true" : "false")
           << ", \"length\": " << jnum(solved ? len : NAN) << ", \"optimal\": " << jnum(ref)
           << ", \"min_clearance_cells\": " << jnum(solved ? clear : NAN)
           << ", \"cpu_ms\": " << jnum(ms);
      if (method) rows << ", \"method\": \"" << method << "\"";
      rows << "},\n";
    };
    double opt_clear = 1e9;
    for (const auto& c : opt.cells)
      opt_clear = std::min(opt_clear, g.clearance_at(c[1] + 0.5, c[0] + 0.5, 1e6));
    record("grid_optimal", opt.found, ref, opt_clear, opt_ms);
    t0 = cpu_ms();
    const auto plan = planner.plan(g, st, gl, hp, *sink);
    const double hapf_ms = cpu_ms() - t0;
    const auto* b = plan.best_path();
    if (b) ++methods[pp::path_method_name(b->method)];
    if (plan.status == pp::PlanStatus::kOk) hapf_wu.push_back(plan.solve.work_units);
    if (args.has("verbose"))
      std::printf(
          "  query %d: %s, component %d cells, backbone %d, solve %d its %.0f WU residual "
          "%.2g, %s, %.1f ms\n",
          count - 1, pp::plan_status_name(plan.status), plan.component_cells, plan.backbone_cells,
          plan.solve.iterations, plan.solve.work_units, plan.solve.relative_residual,
          b ? pp::path_method_name(b->method) : "-", hapf_ms);
    if (plan.status != pp::PlanStatus::kOk && plan.status != pp::PlanStatus::kNoPath)
      std::printf("  query %d: %s %s\n", count - 1, pp::plan_status_name(plan.status),
                  plan.detail.c_str());
    // HAPF: the chosen path (weights 0.25 each) for length; the shortest candidate as well.
    const double raw_clear = b ? pp::polyline_min_clearance_cells(g, b->points) : NAN;
    record("hapf", b != nullptr, b ? b->metrics.length_m : NAN, raw_clear, hapf_ms, true,
           b ? pp::path_method_name(b->method) : nullptr);
    double shortest = INFINITY, sh_clear = NAN;
    for (const auto& c : plan.candidates)
      if (c.reached_goal && c.metrics.length_m < shortest) {
        shortest = c.metrics.length_m;
        sh_clear = c.metrics.min_clearance_m;
      }
    record("hapf_shortest_candidate", b != nullptr, shortest, sh_clear, hapf_ms);
    // The chosen path shortened within the same clearance (issue 13): what the planner follows.
    pp::ShortenStats ss;
    std::vector<std::array<double, 2>> shortened;
    double short_ms = 0;
    if (b) {
      shortened.reserve(b->points.size());
      shortener.reserve(b->points.size());
      t0 = cpu_ms();
      shortener.shorten(g, b->points.data(), b->points.size(), hp.min_clearance_cells,
                        shorten_params, &shortened, &ss);
      short_ms = cpu_ms() - t0;
      ++sh.n;
      sh.cpu.push_back(short_ms);
      if (ss.status == pp::ShortenStatus::kOk) {
        ++sh.ok;
        // Both measured the same way (exact segment distances), independent of the shortener.
        const double cin = raw_clear, cout = pp::polyline_min_clearance_cells(g, shortened);
        sh.clearance_ok += cout >= cin - 1e-9;
        sh.rule_ok += cout >= std::min(cin, hp.min_clearance_cells) - 1e-9;
        sh.margin.push_back(cout - cin);
        sh.in_over_out.push_back(ss.length_out_m / std::max(1e-12, ss.length_in_m));
      }
    }
    const bool have_short = b && ss.status == pp::ShortenStatus::kOk;
    record("hapf_shortened", have_short, have_short ? ss.length_out_m : NAN,
           have_short ? ss.clearance_out_cells : NAN, hapf_ms + short_ms);
    {  // the shortener's view of this query, on the row just written
      std::string r = rows.str();
      r.erase(r.size() - 3);  // "},\n"
      rows.str("");
      rows << r << ", \"raw_length\": " << jnum(b ? b->metrics.length_m : NAN)
           << ", \"raw_min_clearance_cells\": " << jnum(raw_clear)
           << ", \"shorten_cpu_ms\": " << jnum(short_ms) << ", \"shorten_status\": \""
           << (b ? pp::shorten_status_name(ss.status) : "-") << "\"},\n";
    }
    {  // the stricter variant: never below the streamline's own smallest clearance
      pp::ShortenParams strict = shorten_params;
      strict.keep_streamline_min_clearance = true;
      pp::ShortenStats ks;
      std::vector<std::array<double, 2>> kept;
      double keep_ms = 0;
      if (b) {
        kept.reserve(b->points.size());
        t0 = cpu_ms();
        shortener.shorten(g, b->points.data(), b->points.size(), hp.min_clearance_cells, strict,
                          &kept, &ks);
        keep_ms = cpu_ms() - t0;
      }
      const bool have = b && ks.status == pp::ShortenStatus::kOk;
      if (have) sh.keep_clearance_ok += ks.clearance_out_cells >= raw_clear - 1e-9;
      record("hapf_shortened_keep_clearance", have, have ? ks.length_out_m : NAN,
             have ? ks.clearance_out_cells : NAN, hapf_ms + keep_ms);
    }
    {  // all candidates shortened (strict clearance), then chosen: HAPF + all shortening timed
      t0 = cpu_ms();
      planner.plan(g, st, gl, hp_all, *sink, &plan_all);
      const double all_ms = cpu_ms() - t0;
      const pp::CandidatePath* w = plan_all.best_path();
      const bool have = w && !plan_all.shortened.empty();
      if (have) {
        ++sh.all_ok;
        // Measured independently of the shortener: never below the winner's own streamline.
        sh.all_clearance_ok += pp::polyline_min_clearance_cells(g, plan_all.shortened) >=
                               pp::polyline_min_clearance_cells(g, w->points) - 1e-9;
      }
      record("hapf_all_shortened_keep", w != nullptr,
             have ? plan_all.shorten_stats.length_out_m : (w ? w->metrics.length_m : NAN),
             have ? plan_all.shorten_stats.clearance_out_cells : NAN, all_ms);
    }
    if (args.has("png"))
      drawings.push_back(
          {grid_path_points(g, opt), b ? b->points : std::vector<std::array<double, 2>>{},
           have_short ? shortened : std::vector<std::array<double, 2>>{},
           plan_all.best_path() ? plan_all.path() : std::vector<std::array<double, 2>>{}});
    if (!with_ompl) continue;
    for (const std::string n : {"rrt_star", "prm_star", "bit_star"}) {
      if (!solvable) {  // nothing to find: they can only run out of time
        const auto r = run_ompl(n, g, st[0], st[1], gl[0], gl[1], std::min(budget, 0.1),
                                rule.min_clearance_cells);
        record(n, r.solved, NAN, NAN, r.cpu_ms, false);
        continue;
      }
      const auto r = run_ompl(n, g, st[0], st[1], gl[0], gl[1], budget, rule.min_clearance_cells);
      record(n, r.solved, r.length_cells, r.min_clearance_cells, r.cpu_ms);
    }
  }
  std::ostringstream js;
  js << "{\n  \"map\": \"" << map_path << "\",\n  \"scen\": \"" << scen_path
     << "\",\n  \"budget_s\": " << budget << ",\n  \"scenarios\": " << count
     << ",\n  \"solvable_under_rule\": " << n_solvable
     << ",\n  \"rule\": {\"connectivity\": 8, \"corner_cutting\": false, \"min_clearance_cells\": "
     << jnum(rule.min_clearance_cells) << "},\n  \"hapf_methods\": {";
  {
    size_t m = 0;
    for (const auto& [name, c] : methods) js << (m++ ? ", " : "") << "\"" << name << "\": " << c;
  }
  js << "},\n  \"hapf_solve_work_units_median\": " << jnum(median(hapf_wu))
     << ",\n  \"planners\": {\n";
  size_t k = 0;
  for (const auto& [n, a] : acc) {
    double minc = INFINITY;
    for (double c : a.clear) minc = std::min(minc, c);
    js << "    \"" << n << "\": {\"n\": " << a.n << ", \"solved\": " << a.solved
       << ", \"success_rate\": " << jnum(a.n ? static_cast<double>(a.correct) / a.n : NAN)
       << ", \"median_length_ratio\": " << jnum(median(a.ratio)) << ", \"max_length_ratio\": "
       << jnum(a.ratio.empty() ? NAN : *std::max_element(a.ratio.begin(), a.ratio.end()))
       << ", \"min_clearance_cells\": " << jnum(minc) << ", \"mean_slope\": 0"
       << ", \"median_cpu_ms\": " << jnum(median(a.cpu)) << ", \"mean_cpu_ms\": "
       << jnum(a.cpu.empty() ? NAN
                             : std::accumulate(a.cpu.begin(), a.cpu.end(), 0.0) / a.cpu.size())
       << "}" << (++k < acc.size() ? ",\n" : "\n");
  }
  // Raw vs shortened (issue 13 item 4).
  const Acc& a_raw = acc["hapf"];
  const Acc& a_short = acc["hapf_shortened"];
  const double rrt_cpu = acc.count("rrt_star") ? median(acc["rrt_star"].cpu) : NAN;
  const double short_total_cpu = median(a_short.cpu);
  double min_margin = INFINITY;
  for (double m : sh.margin) min_margin = std::min(min_margin, m);
  js << "  },\n  \"shortening\": {\"queries\": " << sh.n << ", \"shortened_ok\": " << sh.ok
     << ", \"raw_median_length_ratio\": " << jnum(median(a_raw.ratio))
     << ", \"shortened_median_length_ratio\": " << jnum(median(a_short.ratio))
     << ", \"shortened_max_length_ratio\": "
     << jnum(a_short.ratio.empty() ? NAN
                                   : *std::max_element(a_short.ratio.begin(), a_short.ratio.end()))
     << ", \"median_shortened_over_raw\": " << jnum(median(sh.in_over_out))
     << ", \"raw_success_rate\": " << jnum(a_raw.n ? double(a_raw.correct) / a_raw.n : NAN)
     << ", \"shortened_success_rate\": "
     << jnum(a_short.n ? double(a_short.correct) / a_short.n : NAN)
     << ", \"median_shorten_cpu_ms\": " << jnum(median(sh.cpu)) << ", \"max_shorten_cpu_ms\": "
     << jnum(sh.cpu.empty() ? NAN : *std::max_element(sh.cpu.begin(), sh.cpu.end()))
     << ", \"clearance_not_below_min_rule_raw\": " << sh.rule_ok
     << ", \"clearance_not_below_raw\": " << sh.clearance_ok
     << ", \"keep_clearance_not_below_raw\": " << sh.keep_clearance_ok
     << ", \"all_candidates_shortened\": " << sh.all_ok
     << ", \"all_candidates_not_below_own_streamline\": " << sh.all_clearance_ok
     << ", \"all_candidates_median_length_ratio\": "
     << jnum(median(acc["hapf_all_shortened_keep"].ratio))
     << ", \"all_candidates_median_cpu_over_rrt_star\": "
     << jnum(median(acc["hapf_all_shortened_keep"].cpu) / rrt_cpu)
     << ", \"keep_clearance_median_length_ratio\": "
     << jnum(median(acc["hapf_shortened_keep_clearance"].ratio))
     << ", \"min_clearance_margin_cells\": " << jnum(sh.margin.empty() ? NAN : min_margin)
     << ", \"median_hapf_plus_shorten_cpu_ms\": " << jnum(short_total_cpu)
     << ", \"median_rrt_star_cpu_ms\": " << jnum(rrt_cpu)
     << ", \"cpu_ratio_vs_rrt_star\": " << jnum(short_total_cpu / rrt_cpu) << "}";
  std::string r = rows.str();
  if (r.size() >= 2) r.erase(r.size() - 2, 1);  // trailing comma
  js << ",\n  \"runs\": [\n" << r << "  ]\n}\n";
  write_text_file(args.str("json"), js.str());
  std::printf(
      "%s: %d queries, %d solvable under the rule (8-connected, no corner cutting, "
      ">= %.2f cells clearance); HAPF methods:",
      map_path.c_str(), count, n_solvable, rule.min_clearance_cells);
  for (const auto& [name, c] : methods) std::printf(" %s %d", name.c_str(), c);
  std::printf("; median solve %.0f WU (solver estimate)\n", median(hapf_wu));
  std::printf("%-24s %5s %8s %10s %10s %10s\n", "planner", "n", "success", "med_ratio", "min_clear",
              "med_cpu_ms");
  for (const auto& [n, a] : acc) {
    double minc = INFINITY;
    for (double c : a.clear) minc = std::min(minc, c);
    std::printf("%-24s %5d %8.3f %10.4f %10.3f %10.2f\n", n.c_str(), a.n,
                a.n ? static_cast<double>(a.correct) / a.n : 0.0, median(a.ratio), minc,
                median(a.cpu));
  }
  std::printf(
      "shortening: median length ratio raw %.4f -> shortened %.4f (shortened/raw %.4f), success "
      "%.3f -> %.3f; clearance: %d/%d not below min(rule %.2f, streamline's), %d/%d not below "
      "the streamline's own minimum (min margin %+.3f cells; with keep_streamline_min_clearance "
      "%d/%d, median ratio %.4f); shortener CPU median %.3f ms max %.3f ms; HAPF+shortening / "
      "RRT* median CPU %.4f\n",
      median(a_raw.ratio), median(a_short.ratio), median(sh.in_over_out),
      a_raw.n ? double(a_raw.correct) / a_raw.n : NAN,
      a_short.n ? double(a_short.correct) / a_short.n : NAN, sh.rule_ok, sh.ok,
      hp.min_clearance_cells, sh.clearance_ok, sh.ok, sh.margin.empty() ? NAN : min_margin,
      sh.keep_clearance_ok, sh.ok, median(acc["hapf_shortened_keep_clearance"].ratio),
      median(sh.cpu), sh.cpu.empty() ? NAN : *std::max_element(sh.cpu.begin(), sh.cpu.end()),
      short_total_cpu / rrt_cpu);
  std::printf(
      "all candidates shortened (each never below its own streamline's smallest clearance), "
      "chosen by cost: median length ratio %.4f, %d/%d shortened, %d/%d not below the winner's "
      "streamline; HAPF+all shortening / RRT* median CPU %.4f\n",
      median(acc["hapf_all_shortened_keep"].ratio), sh.all_ok, sh.n, sh.all_clearance_ok, sh.all_ok,
      median(acc["hapf_all_shortened_keep"].cpu) / rrt_cpu);
  if (args.has("png")) draw_bench_picture(args.str("png") + "_bench_paths.png", g, drawings);
  return 0;
}

}  // namespace polibot::plan_tool
