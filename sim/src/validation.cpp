#include "polibot/sim/validation.hpp"

#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <stdexcept>
#include <tuple>

#include "polibot/sim/simulation.hpp"

namespace polibot::sim {
namespace {

// What a run records besides its sampled series.
struct TraceInfo {
  int64_t step_us = 0;  // sample period of the series
  int imu_stride = 1;   // physics steps per 100 Hz IMU sample
  double sim_s = 0.0, wall_s = 0.0, cpu_s = 0.0;
  // static configuration at the end of the run (left side)
  double static_vals[7] = {};
  double normal_load_n[4] = {};  // N3..N6 at the end of the run (left side)
  double feature_x = 0.0;
  double feature_len = 0.0;
  double profile_rms = 0.0;  // m, over the feature (random profiles), Terrain::profile_rms_m
  double gravity = 0.0;      // m/s^2, the scenario's world
  // W3's centre ahead of A and W6's behind it along the ground at the calibration pitch, m
  // (the geometry file's wheels; the phases of a crossing)
  double w3_ahead_m = 0.0, w6_behind_m = 0.0;
};
struct Trace : TraceInfo {
  // every physics step (run), or decimated (at_stride); pitch: hull pitch, rad (hull_rpy)
  // top1..top3: 1 while spring S1..S3 (left side) is at its top-out (SpringTopOut), else 0
  std::vector<double> t, x, vz, vx, wy, za, pitch, top1, top2, top3;
};
constexpr std::vector<double> Trace::*kSeries[] = {
    &Trace::t,  &Trace::x,     &Trace::vz,   &Trace::vx,   &Trace::wy,
    &Trace::za, &Trace::pitch, &Trace::top1, &Trace::top2, &Trace::top3};
constexpr std::vector<double> Trace::*kTopOut[3] = {&Trace::top1, &Trace::top2, &Trace::top3};

// Wheel i's centre along the ground from A, hull pitched by th (x forward), m.
double ground_x(const VehicleGeometry& g, int i, double th) {
  return g.wheel[i].x * std::cos(th) + g.wheel[i].z * std::sin(th);
}

// Static configuration (Table 4.7 variables) from the final state, thesis conventions.
void static_configuration(const Vehicle& v, double out[7]) {
  double a[3], rpy[3];
  v.hull_position(a);
  v.hull_rpy(rpy);
  const VehicleGeometry& g = v.geometry();
  // W3 centre forward of A in the ground frame: hull (x, z) rotated by the pitch.
  const double th = rpy[1];
  const double x3 = ground_x(g, 2, th);
  out[0] = x3 * 1000.0;  // X_A: A is x3 behind the W3 contact point
  out[1] = (a[2] - v.terrain().base_height(a[0], a[1])) * 1000.0;
  out[2] = th * 180.0 / M_PI;
  for (int i = 0; i < 4; ++i) out[3 + i] = v.side(0).joint_rad[i] * 180.0 / M_PI;
}

struct RunSpec {
  const SimParams* params;
  bool locked;
  double max_duration_s;  // > 0: cap
  double dt_s;            // > 0: physics step override
};

Trace run(const std::string& file, const RunSpec& rs) {
  Scenario sc = load_scenario(file);
  sc.locked = rs.locked;
  if (rs.max_duration_s > 0) sc.duration_s = std::min(sc.duration_s, rs.max_duration_s);
  if (rs.dt_s > 0) sc.physics_dt_s = rs.dt_s;
  Simulation sim(sc, *rs.params);
  Trace tr;
  tr.feature_x = sim.terrain().feature_x_m();
  tr.feature_len = sim.terrain().feature_length_m();
  tr.profile_rms = sim.terrain().profile_rms_m();
  tr.gravity = sc.gravity_m_s2;
  const VehicleGeometry& g = sim.vehicle().geometry();
  tr.w3_ahead_m = ground_x(g, 2, g.calibration_pitch_rad);
  tr.w6_behind_m = -ground_x(g, 5, g.calibration_pitch_rad);
  const auto w0 = std::chrono::steady_clock::now();
  const std::clock_t c0 = std::clock();
  tr.step_us = sim.step_us();
  tr.imu_stride = static_cast<int>(std::max<int64_t>(1, 10000 / sim.step_us()));
  while (!sim.done()) {
    sim.step(nullptr, nullptr);
    const RideSample& r = sim.ride();
    double a[3], rpy[3];
    sim.vehicle().hull_position(a);
    sim.vehicle().hull_rpy(rpy);
    tr.t.push_back(r.t_s);
    tr.x.push_back(r.x_a_m);
    tr.vz.push_back(r.cog_vz_m_s);
    tr.vx.push_back(r.cog_vx_m_s);
    tr.wy.push_back(r.pitch_rate_rad_s);
    tr.za.push_back(a[2] - sim.terrain().base_height(a[0], a[1]));
    tr.pitch.push_back(rpy[1]);
    const SideTruth& left = sim.vehicle().side(0);
    for (int k = 0; k < 3; ++k) {
      const bool top = left.spring_length_m[k] >= g.spring[k].l_max_m - kTopOutMarginM;
      (tr.*kTopOut[k]).push_back(top ? 1.0 : 0.0);
    }
  }
  tr.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
  tr.cpu_s = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
  tr.sim_s = sc.duration_s;
  static_configuration(sim.vehicle(), tr.static_vals);
  for (int i = 0; i < 4; ++i) tr.normal_load_n[i] = sim.vehicle().side(0).normal_load_n[i];
  return tr;
}

// Every stride-th sample of a full-rate trace (the k-th step, k = 1, 2, ..., kept when
// k % stride == 0): stride = imu_stride is the 100 Hz signal of the tables.
Trace at_stride(const Trace& full, int stride) {
  Trace d;
  static_cast<TraceInfo&>(d) = full;
  for (auto series : kSeries)
    for (size_t i = static_cast<size_t>(stride) - 1; i < (full.*series).size(); i += stride)
      (d.*series).push_back((full.*series)[i]);
  d.step_us = full.step_us * stride;
  return d;
}
Trace imu_rate(const Trace& full) { return at_stride(full, full.imu_stride); }

struct Stat {
  double rms = NAN, p2p = NAN;
};
Stat stats(const std::vector<double>& s) {
  Stat r;
  if (s.empty()) return r;
  double sum2 = 0.0, mean = 0.0;
  for (double v : s) mean += v;
  mean /= s.size();
  double lo = 1e300, hi = -1e300;
  for (double v : s) {
    sum2 += (v - mean) * (v - mean);
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  r.rms = std::sqrt(sum2 / s.size());
  r.p2p = hi - lo;
  return r;
}

// The five signals of the thesis tables inside a window, and their statistics.
enum Sig { kBV = 0, kBA = 1, kLA = 2, kAV = 3, kAA = 4, kSigCount = 5 };
struct Windowed {
  std::vector<double> t, x, sig[kSigCount];  // x: of A, m
  Stat st[kSigCount];
  double top_out[3] = {NAN, NAN, NAN};  // share of the window's samples with S1..S3 topped out
  // The run got past x1; an open-ended window (ISO F) is complete unless the rover averaged
  // under half the commanded speed over it (stalled).
  bool completed = false;
  double x_reached = NAN;  // farthest x of A after reaching the speed, m (NaN: never at speed)
};

// Frame of the translational accelerations (BA / VA, LA). The thesis does not say which frame its
// multibody outputs are resolved in: kWorld (used): the CoG's acceleration along the world
// vertical and the initial heading; kHullImu: what a hull-fixed accelerometer reads, the specific
// force (acceleration minus gravity) in the pitched hull frame, as the prototype's IMU measured
// the strips' vertical acceleration that validated the model (section 4.2.4.2). The hull's pitch
// theta then puts g sin(theta) into the longitudinal signal. Rates are frame-independent here.
enum class SignalFrame { kWorld, kHullImu };

// Signals inside the window: from the first sample at 95 % of the commanded speed (the thesis
// runs start at speed) while x0 <= x_A <= x1. Velocity and its 100 Hz difference (what a 100 Hz
// IMU sees): bounce velocity / acceleration, longitudinal acceleration, pitch rate / acceleration.
// g: gravity, m/s^2 (kHullImu only).
Windowed window(const Trace& tr, double v_cmd, double x0, double x1,
                SignalFrame frame = SignalFrame::kWorld, double g = 0.0) {
  Windowed w;
  double top[3] = {};
  bool started = false;
  double vx_sum = 0.0;
  for (size_t i = 1; i < tr.t.size(); ++i) {
    if (!started && tr.vx[i] >= 0.95 * v_cmd) started = true;
    if (started) w.x_reached = std::isnan(w.x_reached) ? tr.x[i] : std::max(w.x_reached, tr.x[i]);
    if (started && tr.x[i] > x1) w.completed = true;
    if (!started || tr.x[i] < x0 || tr.x[i] > x1) continue;
    const double dt = tr.t[i] - tr.t[i - 1];
    double ax = (tr.vx[i] - tr.vx[i - 1]) / dt, az = (tr.vz[i] - tr.vz[i - 1]) / dt;
    if (frame == SignalFrame::kHullImu) {
      // f_body = R_y(theta)^T (a + g e_z), hull_rpy's pitch (getEulerZYX, nose down > 0)
      const double th = tr.pitch[i], c = std::cos(th), s = std::sin(th);
      const double fx = ax, fz = az + g;
      ax = c * fx - s * fz;
      az = s * fx + c * fz;
    }
    w.t.push_back(tr.t[i]);
    w.x.push_back(tr.x[i]);
    vx_sum += tr.vx[i];
    w.sig[kBV].push_back(tr.vz[i]);
    w.sig[kBA].push_back(az);
    w.sig[kLA].push_back(ax);
    w.sig[kAV].push_back(tr.wy[i] * 180.0 / M_PI);
    w.sig[kAA].push_back((tr.wy[i] - tr.wy[i - 1]) / dt * 180.0 / M_PI);
    for (int k = 0; k < 3; ++k) top[k] += (tr.*kTopOut[k])[i];
  }
  if (x1 > 1e8) w.completed = !w.t.empty() && vx_sum / w.t.size() >= 0.5 * v_cmd;
  for (int k = 0; k < kSigCount; ++k) w.st[k] = stats(w.sig[k]);
  for (int k = 0; k < 3; ++k) w.top_out[k] = w.t.empty() ? NAN : top[k] / w.t.size();
  return w;
}

std::string num(double v) {
  if (!std::isfinite(v)) return "null";
  char b[64];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

double ref(const YAML::Node& root, const std::vector<std::string>& path) {
  YAML::Node n = YAML::Clone(root);
  for (const auto& k : path) {
    if (!n.IsMap() || !n[k]) return NAN;
    n.reset(n[k]);  // rebind (operator= would assign into the tree)
  }
  return n.IsScalar() ? n.as<double>() : NAN;
}

// A metric of a table: the signal, the statistic and where the thesis keeps its value.
struct MetricDef {
  const char* name;  // row name without _rms / _p2p
  Sig sig;
  const char* table;  // thesis-reference.json key
  const char* key;    // metric key inside rms / peak_to_peak
};

// Front and rear ends of the vehicle relative to A (idler front, W6 rear), for the windows.
constexpr double kRear = 0.38, kFront = 0.48;
// Window end: the rear wheel W6 has left the obstacle by this much. Not stated in the thesis; its
// one stated lead, 900 mm of flat road before the bump (section 4.2.5.1), is used as the lead-out
// after every obstacle (the same flat road on both sides). window_sensitivity shows 0.2 .. 2 m.
constexpr double kEndMargin = 0.9;

struct Case {
  const char* name;
  const char* file;
  double len;  // feature length along x after feature_x, m (1e9: whole run, < 0: terrain's)
  double v;    // commanded speed, m/s
  std::vector<MetricDef> metrics;
};

const std::vector<Case>& cases() {
  static const std::vector<Case> c = {
      {"bump",
       "bump.yaml",
       0.07,
       0.55,
       {{"BV_m_s", kBV, "table_4_14_bump_0p55", "BV_m_s"},
        {"BA_m_s2", kBA, "table_4_14_bump_0p55", "BA_m_s2"},
        {"AV_deg_s", kAV, "table_4_14_bump_0p55", "AV_deg_s"},
        {"AA_deg_s2", kAA, "table_4_14_bump_0p55", "AA_deg_s2"}}},
      {"ditch",
       "ditch.yaml",
       -1.0,
       0.1,
       {{"VA", kBA, "table_4_15_ditch_0p1", "VA"}, {"LA", kLA, "table_4_15_ditch_0p1", "LA"}}},
      {"step", "step.yaml", 0.0, 0.5, {{"VA", kBA, "table_4_16_step_0p5", "VA"}}},
      {"iso_f", "iso_f.yaml", 1e9, 0.5, {{"VA", kBA, "table_4_17_iso_f_0p5", "VA"}}},
      {"strips_0.1", "strips_0.1.yaml", 1e9, 0.1, {{"VA", kBA, "", "0.1"}}},
      {"strips_0.2", "strips_0.2.yaml", 1e9, 0.2, {{"VA", kBA, "", "0.2"}}}};
  return c;
}

bool is_strips(const Case& c) { return std::string(c.name).rfind("strips", 0) == 0; }

// Window [x0, x1] of a case (x of A), with the end margin after the rear left the obstacle.
void case_window(const Case& c, const Trace& tr, double end_margin, double* x0, double* x1) {
  // len < 0: the obstacle's own length as the terrain built it (the ditch, from its scenario).
  const double len = c.len < 0 ? tr.feature_len : c.len;
  *x0 = -1e9;
  *x1 = len > 1e8 ? 1e9 : tr.feature_x + len + kRear + end_margin;
  if (is_strips(c)) {
    // Riding on the strips: from the rear wheel past the first strip to the front at the last.
    *x0 = tr.feature_x + kRear + 0.1;
    *x1 = tr.feature_x + tr.feature_len - kFront;
  }
}

// Scenario file with one terrain key replaced (for the undocumented-length sweeps).
std::string scenario_variant(const std::string& file, const std::string& key,
                             const std::string& text) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error("cannot read " + file);
  std::ostringstream out;
  std::string line;
  bool found = false;
  while (std::getline(in, line)) {
    const auto p = line.find(key + ":");
    if (p != std::string::npos && line.find_first_not_of(' ') == p) {
      line = line.substr(0, p) + key + ": " + text;
      found = true;
    }
    out << line << "\n";
  }
  if (!found) throw std::runtime_error(file + ": no key " + key);
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("polibot_validate_" + std::to_string(getpid()) + "_" + key + ".yaml"))
                               .string();
  std::ofstream(path) << out.str();
  return path;
}

// Phases of an obstacle crossing (PhaseShare): the x_A edges approach | front | straddle (or
// front+rear) | rear | out, by the first and last road wheels (the raised idler passes over a
// ditch untouched), W3 w3 ahead of A and W6 w6 behind it (TraceInfo). Empty for the flat runs
// (len > 1e8).
constexpr const char* kPhaseNames[5] = {"approach", "front", "straddle", "rear", "out"};
std::vector<double> crossing_edges(double fx, double len, double w3, double w6) {
  if (len > 1e8) return {};
  const double a = fx - w3, b = fx + len - w3, r0 = fx + w6, r1 = fx + len + w6;
  return {-1e9, a, std::min(b, r0), std::max(b, r0), r1, 1e9};
}
// The middle phase's name: an obstacle longer than W3..W6 has both ends over it there.
const char* phase_name(int k, bool longer_than_vehicle) {
  return k == 2 && longer_than_vehicle ? "front+rear" : kPhaseNames[k];
}

// ---- PNG per scenario: the windowed signals, unlocked (blue) and locked (red), with the
// thesis RMS as dashed +-levels (the thesis's figures are images; their numbers are the tables).
void draw_panel(cv::Mat& img, cv::Rect box, const std::string& title, const Windowed w[2], Sig sig,
                const double th_rms[2], const std::vector<double>& edges = {}) {
  cv::rectangle(img, box, cv::Scalar(0, 0, 0), 1);
  double t0 = 1e300, t1 = -1e300, lo = 1e300, hi = -1e300;
  for (int l = 0; l < 2; ++l)
    for (size_t i = 0; i < w[l].t.size(); ++i) {
      t0 = std::min(t0, w[l].t[i] - w[l].t.front());
      t1 = std::max(t1, w[l].t[i] - w[l].t.front());
      lo = std::min(lo, w[l].sig[sig][i]);
      hi = std::max(hi, w[l].sig[sig][i]);
    }
  for (double r : {th_rms[0], th_rms[1]})
    if (std::isfinite(r)) {
      lo = std::min(lo, -r);
      hi = std::max(hi, r);
    }
  if (!(t1 > t0) || !(hi > lo)) return;
  auto px = [&](double t, double v) {
    return cv::Point(
        box.x + static_cast<int>((t - t0) / (t1 - t0) * (box.width - 1)),
        box.y + box.height - 1 - static_cast<int>((v - lo) / (hi - lo) * (box.height - 1)));
  };
  // Phase edges (grey): where the unlocked run's x_A first reaches each inner edge.
  for (size_t k = 1; k + 1 < edges.size(); ++k)
    for (size_t i = 0; i < w[0].x.size(); ++i)
      if (w[0].x[i] >= edges[k]) {
        const double t = w[0].t[i] - w[0].t.front();
        cv::line(img, px(t, lo), px(t, hi), cv::Scalar(160, 160, 160), 1);
        cv::putText(img, kPhaseNames[k], px(t, lo) + cv::Point(3, -4), cv::FONT_HERSHEY_SIMPLEX,
                    0.35, cv::Scalar(120, 120, 120), 1, cv::LINE_AA);
        break;
      }
  const cv::Scalar col[2] = {cv::Scalar(200, 80, 0), cv::Scalar(0, 0, 210)};  // BGR
  for (int l = 0; l < 2; ++l) {
    for (size_t i = 1; i < w[l].t.size(); ++i)
      cv::line(img, px(w[l].t[i - 1] - w[l].t.front(), w[l].sig[sig][i - 1]),
               px(w[l].t[i] - w[l].t.front(), w[l].sig[sig][i]), col[l], 1, cv::LINE_AA);
    if (!std::isfinite(th_rms[l])) continue;
    for (double v : {th_rms[l], -th_rms[l]})
      for (double t = t0; t < t1; t += (t1 - t0) / 60.0)
        cv::line(img, px(t, v), px(std::min(t1, t + (t1 - t0) / 120.0), v), col[l], 2);
  }
  char label[200];
  std::snprintf(label, sizeof label,
                "%s  [%.3g, %.3g] over %.1f s   rms ours %.3g / %.3g  thesis %s / %s",
                title.c_str(), lo, hi, t1 - t0, w[0].st[sig].rms, w[1].st[sig].rms,
                num(th_rms[0]).c_str(), num(th_rms[1]).c_str());
  cv::putText(img, label, cv::Point(box.x + 6, box.y + 16), cv::FONT_HERSHEY_SIMPLEX, 0.42,
              cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
}

void write_png(const std::string& dir, const std::string& name,
               const std::vector<std::string>& titles, const std::vector<Sig>& sigs,
               const std::vector<std::array<double, 2>>& th_rms, const Windowed w[2],
               const std::vector<double>& edges) {
  const int n = static_cast<int>(sigs.size());
  cv::Mat img(40 + 200 * n, 900, CV_8UC3, cv::Scalar(255, 255, 255));
  cv::putText(img,
              name + ": unlocked (blue), locked (red); dashed: thesis rms (+-)" +
                  (edges.empty() ? "" : "; grey: phase starts (unlocked run)"),
              cv::Point(10, 25), cv::FONT_HERSHEY_SIMPLEX, 0.55, cv::Scalar(0, 0, 0), 1,
              cv::LINE_AA);
  for (int i = 0; i < n; ++i) {
    const double r[2] = {th_rms[i][0], th_rms[i][1]};
    draw_panel(img, cv::Rect(10, 40 + 200 * i, 880, 190), titles[i], w, sigs[i], r, edges);
  }
  std::filesystem::create_directories(dir);
  cv::imwrite(dir + "/validate_" + name + ".png", img);
}

void write_static_png(const std::string& dir, const Trace& tr, double z_thesis_mm) {
  Windowed w[2];
  for (size_t i = 0; i < tr.t.size(); ++i) {
    w[0].t.push_back(tr.t[i]);
    w[0].sig[kBV].push_back(tr.za[i] * 1000.0 - z_thesis_mm);
  }
  w[0].st[kBV] = stats(w[0].sig[kBV]);
  w[1] = w[0];
  const double r[2] = {NAN, NAN};
  cv::Mat img(240, 900, CV_8UC3, cv::Scalar(255, 255, 255));
  cv::putText(img, "static: Z_A - thesis Z_A (mm) while settling (thesis: 0)", cv::Point(10, 25),
              cv::FONT_HERSHEY_SIMPLEX, 0.55, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  draw_panel(img, cv::Rect(10, 40, 880, 190), "Z_A error mm", w, kBV, r);
  std::filesystem::create_directories(dir);
  cv::imwrite(dir + "/validate_static.png", img);
}

struct Runner {
  const ValidationOptions& o;
  SimParams params;
  YAML::Node thesis;
  ValidationReport rep;
  double sim_total = 0.0, wall_total = 0.0, cpu_total = 0.0;

  std::string path(const char* f) const { return o.scenario_dir + "/" + f; }
  Trace timed(const std::string& file, bool locked, double cap) {
    Trace t = run(file, RunSpec{&params, locked, cap, o.physics_dt_s});
    sim_total += t.sim_s;
    wall_total += t.wall_s;
    cpu_total += t.cpu_s;
    return t;
  }
  void static_case();
  void dynamic_case(const Case& c);
  void sweeps(const Case& c, const Trace full[2], const Trace tr[2]);
  void sensitivity(const Case& c, const Trace tr[2]);
  void rate_sweep(const Case& c, const Trace full[2]);
  void lead_sweep(const Case& c, const Trace tr[2]);
  void frame_sweep(const Case& c, const Trace tr[2]);
  void ditch_length_sweep(const Case& c);
  void phase_shares(const Case& c, bool longer_than_vehicle, const std::vector<double>& edges,
                    const Windowed w[2]);
  void iso_f_sweep(const Case& c, const Trace tr[2]);
  // text: the key's replacement when it is not the number (the row still records value).
  void key_variant(const Case& c, const char* key, double value, const char* text = nullptr);
};

// Static (Table 4.7): unlocked and locked give the same rest pose.
void Runner::static_case() {
  const Trace full = timed(path("static.yaml"), false, -1);
  rep.physics_dt_s.push_back({"static", full.step_us * 1e-6});
  const Trace u = imu_rate(full);
  const char* names[7] = {"X_A_mm",     "Z_A_mm",     "theta_deg", "theta1_deg",
                          "theta2_deg", "theta3_deg", "theta4_deg"};
  const YAML::Node real = thesis["table_4_7_static"]["real_robot"];
  const bool have = real && real.IsSequence();
  for (int i = 0; i < 4; ++i) rep.static_normal_load_n[i] = full.normal_load_n[i];
  for (int i = 0; i < 7; ++i)
    rep.rows.push_back({"static", names[i], u.static_vals[i], u.static_vals[i],
                        have ? real[i].as<double>() : NAN, NAN});
  if (!o.png_dir.empty()) write_static_png(o.png_dir, u, have ? real[1].as<double>() : 0.0);
}

void Runner::dynamic_case(const Case& c) {
  const std::string n = c.name;
  const double cap = o.reduced && n == "iso_f" ? 12.0 : -1.0;
  const Trace full[2] = {timed(path(c.file), false, cap), timed(path(c.file), true, cap)};
  const Trace tr[2] = {imu_rate(full[0]), imu_rate(full[1])};
  rep.physics_dt_s.push_back({n, full[0].step_us * 1e-6});
  Windowed w[2];
  for (int l = 0; l < 2; ++l) {
    double x0, x1;
    case_window(c, tr[l], kEndMargin, &x0, &x1);
    w[l] = window(tr[l], c.v, x0, x1);
    if (!w[l].completed)
      rep.incomplete_windows.push_back(
          {n, l == 0 ? "unlocked" : "locked", w[l].x_reached, x1 > 1e8 ? NAN : x1});
  }
  rep.top_out.push_back({n, {w[0].top_out[0], w[0].top_out[1], w[0].top_out[2]}});
  std::vector<std::string> titles;
  std::vector<Sig> sigs;
  std::vector<std::array<double, 2>> th_rms;
  for (const MetricDef& m : c.metrics) {
    double th[2][2];  // [rms, p2p][unlocked, locked]
    for (int l = 0; l < 2; ++l) {
      const char* lk = l == 0 ? "unlocked" : "locked";
      if (is_strips(c)) {  // one simulated value (suspension working) and the measured one
        th[0][l] = l == 0 ? ref(thesis, {"strips_section_4_2_4_2", "vertical_acc_rms_m_s2", m.key,
                                         "simulated"})
                          : NAN;
        th[1][l] = NAN;
      } else {
        th[0][l] = ref(thesis, {m.table, "rms", lk, m.key});
        th[1][l] = ref(thesis, {m.table, "peak_to_peak", lk, m.key});
      }
    }
    const std::string base = m.name;
    rep.rows.push_back({n, base + "_rms", w[0].st[m.sig].rms, w[1].st[m.sig].rms, th[0][0],
                        th[0][1], w[0].completed, w[1].completed});
    if (!is_strips(c))
      rep.rows.push_back({n, base + "_p2p", w[0].st[m.sig].p2p, w[1].st[m.sig].p2p, th[1][0],
                          th[1][1], w[0].completed, w[1].completed});
    titles.push_back(base);
    sigs.push_back(m.sig);
    th_rms.push_back({th[0][0], th[0][1]});
  }
  const double len = c.len < 0 ? tr[0].feature_len : c.len;
  const std::vector<double> edges =
      crossing_edges(tr[0].feature_x, len, tr[0].w3_ahead_m, tr[0].w6_behind_m);
  if (!o.png_dir.empty()) write_png(o.png_dir, n, titles, sigs, th_rms, w, edges);
  if (!edges.empty()) phase_shares(c, len > tr[0].w3_ahead_m + tr[0].w6_behind_m, edges, w);
  if (o.sensitivity) sweeps(c, full, tr);
}

// The crossing's phases (PhaseShare) for every RMS figure of an obstacle case.
void Runner::phase_shares(const Case& c, bool longer_than_vehicle, const std::vector<double>& edges,
                          const Windowed w[2]) {
  for (const MetricDef& m : c.metrics) {
    const std::vector<double> u = mean_square_shares(w[0].x, w[0].sig[m.sig], edges);
    const std::vector<double> l = mean_square_shares(w[1].x, w[1].sig[m.sig], edges);
    for (int k = 0; k < 5; ++k)
      rep.phases.push_back({c.name, std::string(m.name) + "_rms",
                            phase_name(k, longer_than_vehicle), edges[k], edges[k + 1], u[k],
                            l[k]});
  }
}

// Every sweep of the undocumented choices for case c (full: physics-step traces, tr: 100 Hz).
void Runner::sweeps(const Case& c, const Trace full[2], const Trace tr[2]) {
  const std::string n = c.name;
  sensitivity(c, tr);
  rate_sweep(c, full);
  lead_sweep(c, tr);
  frame_sweep(c, tr);
  if (!o.reduced && n == "ditch") ditch_length_sweep(c);
  if (!o.reduced && n == "iso_f") iso_f_sweep(c, tr);
  // The drive: the ride scenarios impose the sprocket speed as the thesis's runs do (section
  // 4.2.5.1, stated for the bump); the rover's own drive (DC motor under the firmware's speed
  // loop, which yields to load) is the alternative, row value 0 (1 = imposed, the value used).
  if (!o.reduced && !is_strips(c)) key_variant(c, "drive", 0.0, "motor");
}

// The window end (how far past the obstacle the run is measured) is not in the thesis: the RMS
// of a transient falls as the window grows. ISO F: whole run vs the profile only.
void Runner::sensitivity(const Case& c, const Trace tr[2]) {
  if (is_strips(c)) return;
  const bool iso = std::string(c.name) == "iso_f";
  const bool ditch = std::string(c.name) == "ditch";
  const std::vector<double> values = iso     ? std::vector<double>{0.0, 1.0}
                                     : ditch ? std::vector<double>{0.2, 0.5, 0.9}
                                             : std::vector<double>{0.2, 0.5, 0.9, 2.0};
  for (double v : values) {
    Windowed w[2];
    for (int l = 0; l < 2; ++l) {
      double x0, x1;
      case_window(c, tr[l], v, &x0, &x1);
      if (iso && v > 0.5) {  // the profile only: from its start to its end (fades included)
        x0 = tr[l].feature_x;
        x1 = tr[l].feature_x + tr[l].feature_len;
      }
      w[l] = window(tr[l], c.v, x0, x1);
    }
    const bool chosen = iso ? v == 0.0 : v == kEndMargin;
    for (const MetricDef& m : c.metrics)
      rep.sensitivity.push_back({c.name, std::string(m.name) + "_rms",
                                 iso ? "profile_only" : "window_end_margin_m", v, chosen,
                                 w[0].st[m.sig].rms, w[1].st[m.sig].rms});
  }
}

// The output rate: the thesis's accelerations are multibody outputs at a rate it does not give;
// the tables use what a 100 Hz IMU sees (100 Hz velocity differences). An impact's peak and a
// spiky signal's RMS grow with the rate (a velocity difference over 1 / rate averages the
// acceleration over that interval), so the sweep shows RMS and peak-to-peak at 20 .. 1000 Hz
// (rates that are whole multiples of the physics step only).
void Runner::rate_sweep(const Case& c, const Trace full[2]) {
  for (double hz : {20.0, 50.0, 100.0, 200.0, 1000.0}) {
    const double steps = 1e6 / (hz * static_cast<double>(full[0].step_us));
    const int stride = static_cast<int>(std::lround(steps));
    if (stride < 1 || std::abs(steps - stride) > 1e-9) continue;
    Windowed w[2];
    for (int l = 0; l < 2; ++l) {
      const Trace d = at_stride(full[l], stride);
      double x0, x1;
      case_window(c, d, kEndMargin, &x0, &x1);
      w[l] = window(d, c.v, x0, x1);
    }
    const bool chosen = stride == full[0].imu_stride;
    for (const MetricDef& m : c.metrics) {
      rep.sensitivity.push_back({c.name, std::string(m.name) + "_rms", "output_rate_hz", hz, chosen,
                                 w[0].st[m.sig].rms, w[1].st[m.sig].rms});
      if (!is_strips(c))
        rep.sensitivity.push_back({c.name, std::string(m.name) + "_p2p", "output_rate_hz", hz,
                                   chosen, w[0].st[m.sig].p2p, w[1].st[m.sig].p2p});
    }
  }
}

// The window start: the tables measure from the first sample at speed (the runs start 0.6 m or
// more before the obstacle: the bump's stated 900 mm lead); a window that starts when the front
// is only this close to the obstacle holds less flat road, so a transient's RMS grows. Not for
// ISO F and the strips (whole runs / on the feature). The row of the value used gives the lead
// of the unlocked run (front of the vehicle to the obstacle at the first sample at speed).
void Runner::lead_sweep(const Case& c, const Trace tr[2]) {
  if (is_strips(c) || c.len > 1e8) return;
  double used = NAN;
  for (size_t i = 0; i < tr[0].t.size(); ++i)
    if (tr[0].vx[i] >= 0.95 * c.v) {
      used = tr[0].feature_x - kFront - tr[0].x[i];
      break;
    }
  if (!std::isfinite(used)) return;  // never at speed: no window to move
  for (double lead : {used, 0.3, 0.1}) {
    Windowed w[2];
    for (int l = 0; l < 2; ++l) {
      double x0, x1;
      case_window(c, tr[l], kEndMargin, &x0, &x1);
      if (lead != used) x0 = tr[l].feature_x - kFront - lead;
      w[l] = window(tr[l], c.v, x0, x1);
    }
    for (const MetricDef& m : c.metrics)
      rep.sensitivity.push_back({c.name, std::string(m.name) + "_rms", "window_lead_m", lead,
                                 lead == used, w[0].st[m.sig].rms, w[1].st[m.sig].rms});
  }
}

// The accelerations' frame (SignalFrame): the world frame is used; the hull-fixed IMU's specific
// force (value 1) is the alternative. Only the translational accelerations move (BA / VA, LA).
void Runner::frame_sweep(const Case& c, const Trace tr[2]) {
  for (SignalFrame f : {SignalFrame::kWorld, SignalFrame::kHullImu}) {
    Windowed w[2];
    for (int l = 0; l < 2; ++l) {
      double x0, x1;
      case_window(c, tr[l], kEndMargin, &x0, &x1);
      w[l] = window(tr[l], c.v, x0, x1, f, tr[l].gravity);
    }
    for (const MetricDef& m : c.metrics)
      if (m.sig == kBA || m.sig == kLA)
        rep.sensitivity.push_back({c.name, std::string(m.name) + "_rms", "signal_frame",
                                   f == SignalFrame::kHullImu ? 1.0 : 0.0, f == SignalFrame::kWorld,
                                   w[0].st[m.sig].rms, w[1].st[m.sig].rms});
  }
}

// Ditch length: Fig. 4.36's dimensions are not in the text; "shorter than the wheelbase" (630 mm
// first to last road wheel) with the depth = W3 radius. 0.4 m is used; 0.3 and 0.5 m bracket it.
void Runner::ditch_length_sweep(const Case& c) {
  for (double len : {0.3, 0.5}) key_variant(c, "ditch_length_m", len);
}

// ISO F: the thesis gives the class, not the band nor the realisation. The band's upper limit
// (10 cycles/m used: a 0.1 m wavelength, the shoe pitch's order) is swept over 5 and 20
// cycles/m, and the next two seeds show how much one 12 m realisation moves the RMS (with the
// profile's own RMS; the thesis's profile: 38.3 mm, Fig. 4.41).
void Runner::iso_f_sweep(const Case& c, const Trace tr[2]) {
  const double seed = static_cast<double>(load_scenario(path(c.file)).seed);
  rep.sensitivity.push_back(
      {c.name, "profile_rms_m", "seed", seed, true, tr[0].profile_rms, tr[1].profile_rms});
  for (double n_max : {5.0, 20.0}) key_variant(c, "n_max_cycles_m", n_max);
  for (double other : {seed + 1.0, seed + 2.0}) key_variant(c, "seed", other);
}

// Both runs of case c with one scenario key replaced; its RMS figures into the sensitivity rows
// (and the profile's RMS, for random profiles).
void Runner::key_variant(const Case& c, const char* key, double value, const char* text) {
  const std::string f = scenario_variant(path(c.file), key, text ? text : num(value));
  const Trace tr[2] = {imu_rate(timed(f, false, -1)), imu_rate(timed(f, true, -1))};
  std::filesystem::remove(f);
  Windowed w[2];
  for (int l = 0; l < 2; ++l) {
    double x0, x1;
    case_window(c, tr[l], kEndMargin, &x0, &x1);
    w[l] = window(tr[l], c.v, x0, x1);
  }
  for (const MetricDef& m : c.metrics)
    rep.sensitivity.push_back({c.name, std::string(m.name) + "_rms", key, value, false,
                               w[0].st[m.sig].rms, w[1].st[m.sig].rms});
  if (tr[0].profile_rms > 0.0)
    rep.sensitivity.push_back(
        {c.name, "profile_rms_m", key, value, false, tr[0].profile_rms, tr[1].profile_rms});
}

bool within_35(double v, double t) {
  return std::isfinite(v) && std::isfinite(t) && std::abs(v - t) <= 0.35 * std::abs(t);
}

// The goal's ratios (scenario, metric), one per table; their scenarios are the goal's tables.
const std::pair<const char*, const char*> kGoalRatios[] = {
    {"bump", "BA_m_s2_rms"}, {"ditch", "VA_rms"}, {"step", "VA_rms"}, {"iso_f", "VA_rms"}};

// An RMS figure of Tables 4.14-4.17 (the goal counts these).
bool is_goal_figure(const ValidationRow& r) {
  const bool table = std::any_of(std::begin(kGoalRatios), std::end(kGoalRatios),
                                 [&](const auto& sm) { return r.scenario == sm.first; });
  return table && r.metric.size() > 4 && r.metric.compare(r.metric.size() - 4, 4, "_rms") == 0;
}

}  // namespace

std::vector<double> mean_square_shares(const std::vector<double>& x, const std::vector<double>& s,
                                       const std::vector<double>& edges) {
  if (x.size() != s.size())
    throw std::invalid_argument("mean_square_shares: " + std::to_string(x.size()) +
                                " positions for " + std::to_string(s.size()) + " samples");
  std::vector<double> share(edges.size() > 1 ? edges.size() - 1 : 0, 0.0);
  if (s.empty() || share.empty()) return share;
  double mean = 0.0;
  for (double v : s) mean += v;
  mean /= static_cast<double>(s.size());
  double total = 0.0;
  for (size_t i = 0; i < s.size(); ++i) {
    const double d2 = (s[i] - mean) * (s[i] - mean);
    total += d2;
    for (size_t k = 0; k < share.size(); ++k)
      if (x[i] >= edges[k] && x[i] < edges[k + 1]) {
        share[k] += d2;
        break;
      }
  }
  if (total > 0.0)  // a flat signal leaves every share at 0
    for (double& v : share) v /= total;
  return share;
}

ValidationGoals validation_goals(const std::vector<ValidationRow>& rows) {
  ValidationGoals g;
  for (const ValidationRow& r : rows) {
    if (is_goal_figure(r))
      for (const auto& [v, t, done] : {std::tuple{r.unlocked, r.th_unlocked, r.complete_unlocked},
                                       {r.locked, r.th_locked, r.complete_locked}}) {
        ++g.rms_figures;
        g.rms_within += done && within_35(v, t) ? 1 : 0;  // a stalled run measures nothing
      }
    if (r.scenario == "static" && std::isfinite(r.th_unlocked) && r.th_unlocked != 0.0) {
      const double dev = std::abs(r.unlocked / r.th_unlocked - 1.0) * 100.0;
      g.static_max_deviation_pct = std::isfinite(g.static_max_deviation_pct)
                                       ? std::max(g.static_max_deviation_pct, dev)
                                       : dev;
    }
    for (const auto& [sc, m] : kGoalRatios)
      if (r.scenario == sc && r.metric == m)
        g.ratios.push_back({sc, m, r.unlocked / r.locked, r.th_unlocked / r.th_locked,
                            r.complete_unlocked && r.complete_locked});
  }
  return g;
}

namespace {

// One figure (a row, one lock state) against its range over the swept choices.
FigureVerdict figure_verdict(const ValidationRow& r, bool locked,
                             const std::vector<SensitivityRow>& sens) {
  FigureVerdict f{r.scenario,
                  r.metric,
                  locked ? "locked" : "unlocked",
                  locked ? r.locked : r.unlocked,
                  locked ? r.th_locked : r.th_unlocked,
                  0.0,
                  0.0,
                  "",
                  ""};
  f.lowest = f.highest = f.ours;
  bool reached = within_35(f.ours, f.thesis);
  double best = std::abs(f.ours / f.thesis - 1.0);
  for (const SensitivityRow& s : sens) {
    if (s.scenario != r.scenario || s.metric != r.metric || s.chosen) continue;
    const double v = locked ? s.locked : s.unlocked;
    if (!std::isfinite(v)) continue;
    f.lowest = std::min(f.lowest, v);
    f.highest = std::max(f.highest, v);
    reached = reached || within_35(v, f.thesis);
    if (std::abs(v / f.thesis - 1.0) < best) {
      best = std::abs(v / f.thesis - 1.0);
      char buf[96];
      std::snprintf(buf, sizeof buf, "%s=%g", s.parameter.c_str(), s.value);
      f.nearest = buf;
    }
  }
  f.verdict = within_35(f.ours, f.thesis) ? "within" : reached ? "window" : "model";
  if (!(locked ? r.complete_locked : r.complete_unlocked)) f.verdict = "incomplete";
  if (f.nearest.empty()) f.nearest = "as used";
  return f;
}

}  // namespace

ValidationVerdicts validation_verdicts(const ValidationReport& rep) {
  ValidationVerdicts out;
  for (const ValidationRow& r : rep.rows) {
    if (!is_goal_figure(r)) continue;
    for (bool locked : {false, true}) {
      out.figures.push_back(figure_verdict(r, locked, rep.sensitivity));
      const std::string& v = out.figures.back().verdict;
      ++(v == "within"   ? out.within
         : v == "window" ? out.window
         : v == "model"  ? out.model
                         : out.incomplete);
    }
  }
  for (const SensitivityRow& s : rep.sensitivity) {
    if (s.chosen || std::any_of(out.choices.begin(), out.choices.end(), [&](const ChoiceCount& c) {
          return c.parameter == s.parameter && c.value == s.value;
        }))
      continue;
    if (std::none_of(out.figures.begin(), out.figures.end(), [&](const FigureVerdict& f) {
          return f.scenario == s.scenario && f.metric == s.metric;
        }))
      continue;  // a peak-to-peak or profile row: not a choice any figure takes
    ChoiceCount cc{s.parameter, s.value, 0};
    for (const FigureVerdict& f : out.figures) {
      double v = f.ours;
      for (const SensitivityRow& t : rep.sensitivity)
        if (t.scenario == f.scenario && t.metric == f.metric && t.parameter == s.parameter &&
            t.value == s.value)
          v = f.mode == "locked" ? t.locked : t.unlocked;
      cc.within += within_35(v, f.thesis) ? 1 : 0;
    }
    out.choices.push_back(cc);
  }
  for (const SuspensionRatio& g : validation_goals(rep.rows).ratios) {
    RatioRange rr{g.scenario, g.metric, g.ours, g.ours};
    for (const SensitivityRow& s : rep.sensitivity)
      if (s.scenario == g.scenario && s.metric == g.metric && !s.chosen && s.locked != 0.0 &&
          std::isfinite(s.unlocked / s.locked)) {
        rr.lowest = std::min(rr.lowest, s.unlocked / s.locked);
        rr.highest = std::max(rr.highest, s.unlocked / s.locked);
      }
    out.ratios.push_back(rr);
  }
  return out;
}

ValidationReport validate_against_thesis(const ValidationOptions& o) {
  Runner r{o, load_sim_params(o.params_path), YAML::LoadFile(o.reference_json), {}};
  if (o.implicit_arms >= 0) r.params.vehicle.implicit_arms = o.implicit_arms != 0;
  r.rep.reduced = o.reduced;
  auto selected = [&](const std::string& n) {
    return o.only.empty() || std::find(o.only.begin(), o.only.end(), n) != o.only.end();
  };
  std::string known = "static";
  for (const Case& c : cases()) known += std::string(", ") + c.name;
  for (const std::string& n : o.only)
    if (n != "static" &&
        std::none_of(cases().begin(), cases().end(), [&](const Case& c) { return n == c.name; }))
      throw std::invalid_argument("validate: unknown scenario '" + n + "' (" + known + ")");
  if (selected("static")) r.static_case();
  for (const Case& c : cases())
    if (selected(c.name)) r.dynamic_case(c);
  r.rep.realtime_factor = r.wall_total > 0 ? r.sim_total / r.wall_total : 0.0;
  r.rep.cpu_realtime_factor = r.cpu_total > 0 ? r.sim_total / r.cpu_total : 0.0;
  return r.rep;
}

std::string validation_json(const ValidationReport& rep) {
  std::map<std::string, std::vector<const ValidationRow*>> by;
  std::vector<std::string> order;
  for (const ValidationRow& r : rep.rows) {
    if (!by.count(r.scenario)) order.push_back(r.scenario);
    by[r.scenario].push_back(&r);
  }
  std::ostringstream js;
  js << "{\n  \"realtime_factor\": " << num(rep.realtime_factor)
     << ",\n  \"realtime_factor_cpu_time\": " << num(rep.cpu_realtime_factor)
     << ",\n  \"reduced\": " << (rep.reduced ? "true" : "false") << ",\n  \"physics_dt_s\": {";
  for (size_t i = 0; i < rep.physics_dt_s.size(); ++i)
    js << (i ? ", " : "") << "\"" << rep.physics_dt_s[i].first
       << "\": " << num(rep.physics_dt_s[i].second);
  js << "},\n  \"static_normal_load_n\": [";
  for (int i = 0; i < 4; ++i) js << (i ? ", " : "") << num(rep.static_normal_load_n[i]);
  js << "],\n  \"scenarios\": {\n";
  for (size_t i = 0; i < order.size(); ++i) {
    js << "    \"" << order[i] << "\": {\n";
    const auto& rs = by[order[i]];
    for (size_t j = 0; j < rs.size(); ++j) {
      const ValidationRow& r = *rs[j];
      js << "      \"" << r.metric << "_unlocked\": " << num(r.unlocked) << ",\n"
         << "      \"" << r.metric << "_locked\": " << num(r.locked) << ",\n"
         << "      \"" << r.metric << "_thesis_unlocked\": " << num(r.th_unlocked) << ",\n"
         << "      \"" << r.metric << "_thesis_locked\": " << num(r.th_locked)
         << (j + 1 < rs.size() ? ",\n" : "\n");
    }
    js << "    }" << (i + 1 < order.size() ? ",\n" : "\n");
  }
  js << "  },\n  \"window_sensitivity\": [";
  for (size_t i = 0; i < rep.sensitivity.size(); ++i) {
    const SensitivityRow& s = rep.sensitivity[i];
    js << (i ? ",\n" : "\n") << "    {\"scenario\": \"" << s.scenario << "\", \"metric\": \""
       << s.metric << "\", \"parameter\": \"" << s.parameter << "\", \"value\": " << num(s.value)
       << ", \"chosen\": " << (s.chosen ? "true" : "false") << ", \"unlocked\": " << num(s.unlocked)
       << ", \"locked\": " << num(s.locked) << "}";
  }
  js << "\n  ],\n  \"phases\": [";
  for (size_t i = 0; i < rep.phases.size(); ++i) {
    const PhaseShare& p = rep.phases[i];
    js << (i ? ",\n" : "\n") << "    {\"scenario\": \"" << p.scenario << "\", \"metric\": \""
       << p.metric << "\", \"phase\": \"" << p.phase << "\", \"x0_m\": " << num(p.x0_m)
       << ", \"x1_m\": " << num(p.x1_m) << ", \"unlocked\": " << num(p.unlocked)
       << ", \"locked\": " << num(p.locked) << "}";
  }
  js << "\n  ],\n  \"spring_top_out\": [";
  for (size_t i = 0; i < rep.top_out.size(); ++i)
    for (int k = 0; k < 3; ++k)
      js << (i || k ? ",\n" : "\n") << "    {\"scenario\": \"" << rep.top_out[i].scenario
         << "\", \"spring\": \"S" << k + 1 << "\", \"unlocked\": " << num(rep.top_out[i].share[k])
         << "}";
  const ValidationGoals g = validation_goals(rep.rows);
  js << "\n  ],\n  \"goals\": {\"rms_within_35_pct\": " << g.rms_within
     << ", \"rms_figures\": " << g.rms_figures
     << ", \"static_max_deviation_pct\": " << num(g.static_max_deviation_pct)
     << ", \"suspension_ratio\": [";
  const ValidationVerdicts vv = validation_verdicts(rep);
  for (size_t i = 0; i < g.ratios.size(); ++i)
    js << (i ? ", " : "") << "{\"scenario\": \"" << g.ratios[i].scenario << "\", \"metric\": \""
       << g.ratios[i].metric << "\", \"ours\": " << num(g.ratios[i].ours)
       << ", \"thesis\": " << num(g.ratios[i].thesis)
       << ", \"lowest\": " << num(vv.ratios[i].lowest)
       << ", \"highest\": " << num(vv.ratios[i].highest)
       << ", \"complete\": " << (g.ratios[i].complete ? "true" : "false") << "}";
  js << "],\n    \"figure_verdicts\": {\"within\": " << vv.within << ", \"window\": " << vv.window
     << ", \"model\": " << vv.model << ", \"incomplete\": " << vv.incomplete
     << "},\n    \"figures\": [";
  for (size_t i = 0; i < vv.figures.size(); ++i) {
    const FigureVerdict& f = vv.figures[i];
    js << (i ? ",\n" : "\n") << "      {\"scenario\": \"" << f.scenario << "\", \"metric\": \""
       << f.metric << "\", \"mode\": \"" << f.mode << "\", \"ours\": " << num(f.ours)
       << ", \"thesis\": " << num(f.thesis) << ", \"lowest\": " << num(f.lowest)
       << ", \"highest\": " << num(f.highest) << ", \"verdict\": \"" << f.verdict
       << "\", \"nearest\": \"" << f.nearest << "\"}";
  }
  js << "],\n    \"choices\": [";
  for (size_t i = 0; i < vv.choices.size(); ++i)
    js << (i ? ", " : "") << "{\"parameter\": \"" << vv.choices[i].parameter
       << "\", \"value\": " << num(vv.choices[i].value) << ", \"within\": " << vv.choices[i].within
       << "}";
  js << "]},\n  \"incomplete_windows\": [";
  for (size_t i = 0; i < rep.incomplete_windows.size(); ++i) {
    const IncompleteWindow& iw = rep.incomplete_windows[i];
    js << (i ? ", " : "") << "{\"scenario\": \"" << iw.scenario << "\", \"mode\": \"" << iw.mode
       << "\", \"x_reached_m\": " << num(iw.x_reached_m) << ", \"x_end_m\": " << num(iw.x_end_m)
       << "}";
  }
  js << "]\n}\n";
  return js.str();
}

namespace {

// The verdict table: which misses a plausible window / rate / length would explain.
void print_verdicts(const ValidationVerdicts& vv) {
  std::printf(
      "# each RMS figure over the undocumented choices (one at a time): within / window (within "
      "+-35 %% at some choice) / model (at none) / incomplete (the run did not get through): %d / "
      "%d / %d / %d\n",
      vv.within, vv.window, vv.model, vv.incomplete);
  for (const FigureVerdict& f : vv.figures)
    std::printf("%-11s %-14s %-8s %9.4g (thesis %9.4g) range %9.4g .. %-9.4g %-6s nearest %s\n",
                f.scenario.c_str(), f.metric.c_str(), f.mode.c_str(), f.ours, f.thesis, f.lowest,
                f.highest, f.verdict.c_str(), f.nearest.c_str());
  std::printf("# within +-35 %% with one choice applied wherever it applies (the rest as used):");
  for (const ChoiceCount& c : vv.choices)
    std::printf(" %s=%g %d", c.parameter.c_str(), c.value, c.within);
  std::printf("\n# unlocked / locked over the same choices:");
  for (const RatioRange& r : vv.ratios)
    std::printf(" %s %s %.2f .. %.2f%s", r.scenario.c_str(), r.metric.c_str(), r.lowest, r.highest,
                r.highest < 1.0  ? " (lowered at every choice)"
                : r.lowest < 1.0 ? " (lowered at some)"
                                 : " (NOT LOWERED at any)");
  std::printf("\n");
}

}  // namespace

void print_validation_table(const ValidationReport& rep) {
  std::printf("%-11s %-14s %11s %11s %11s %11s  %s\n", "scenario", "metric", "unlocked", "thesis_u",
              "locked", "thesis_l", "within +-35%");
  auto ok = [](double v, double t) {
    if (!std::isfinite(t) || !std::isfinite(v)) return std::string("-");
    return within_35(v, t) ? std::string("yes") : std::string("NO");
  };
  for (const ValidationRow& r : rep.rows)
    std::printf("%-11s %-14s %11.4g %11.4g %11.4g %11.4g  %s/%s\n", r.scenario.c_str(),
                r.metric.c_str(), r.unlocked, r.th_unlocked, r.locked, r.th_locked,
                ok(r.unlocked, r.th_unlocked).c_str(), ok(r.locked, r.th_locked).c_str());
  if (!rep.sensitivity.empty()) {
    std::printf("# undocumented choices: how the RMS moves (* = the value used above)\n");
    for (const SensitivityRow& s : rep.sensitivity)
      std::printf("%-11s %-14s %-20s %6.2f%s %11.4g %11.4g\n", s.scenario.c_str(), s.metric.c_str(),
                  s.parameter.c_str(), s.value, s.chosen ? "*" : " ", s.unlocked, s.locked);
  }
  if (!rep.phases.empty())
    std::printf(
        "# where each RMS comes from: share of its mean square per phase of the crossing "
        "(x of A), unlocked / locked\n");
  for (size_t i = 0; i < rep.phases.size(); ++i) {
    const PhaseShare& p = rep.phases[i];
    const bool first =
        i == 0 || rep.phases[i - 1].metric != p.metric || rep.phases[i - 1].scenario != p.scenario;
    if (first) std::printf("%-11s %-14s", p.scenario.c_str(), p.metric.c_str());
    std::printf(" %s %.2f/%.2f", p.phase.c_str(), p.unlocked, p.locked);
    const bool last = i + 1 == rep.phases.size() || rep.phases[i + 1].metric != p.metric ||
                      rep.phases[i + 1].scenario != p.scenario;
    if (last) std::printf("\n");
  }
  if (std::isfinite(rep.static_normal_load_n[0]))
    std::printf("static rest loads N3..N6 (left side), N: %.0f %.0f %.0f %.0f\n",
                rep.static_normal_load_n[0], rep.static_normal_load_n[1],
                rep.static_normal_load_n[2], rep.static_normal_load_n[3]);
  if (!rep.top_out.empty())
    std::printf(
        "# unlocked: share of the window with each spring at its top-out (the arm on its stop)\n");
  for (const SpringTopOut& t : rep.top_out)
    std::printf("%-11s S1 %.2f  S2 %.2f  S3 %.2f\n", t.scenario.c_str(), t.share[0], t.share[1],
                t.share[2]);
  const ValidationGoals g = validation_goals(rep.rows);
  std::printf(
      "# goals: %d of %d RMS figures (Tables 4.14-4.17) within +-35 %%; static (Table 4.7) "
      "largest deviation %.1f %%\n# unlocked / locked RMS, ours (thesis):",
      g.rms_within, g.rms_figures, g.static_max_deviation_pct);
  for (const SuspensionRatio& r : g.ratios)
    std::printf(" %s %s %.2f (%.2f)%s", r.scenario.c_str(), r.metric.c_str(), r.ours, r.thesis,
                !r.complete    ? " WINDOW NOT COMPLETED"
                : r.ours < 1.0 ? ""
                               : " NOT LOWERED");
  std::printf("\n");
  for (const IncompleteWindow& iw : rep.incomplete_windows)
    if (std::isnan(iw.x_end_m))
      std::printf(
          "# WINDOW NOT COMPLETED: %s %s averaged under half the commanded speed over its "
          "open-ended window (stalled; x_A reached %.3f m): its figures count as not within\n",
          iw.scenario.c_str(), iw.mode.c_str(), iw.x_reached_m);
    else
      std::printf(
          "# WINDOW NOT COMPLETED: %s %s reached x_A %.3f m of the window's %.3f m (stalled, or "
          "the run ended first): its figures are over a stuck rover and count as not within\n",
          iw.scenario.c_str(), iw.mode.c_str(), iw.x_reached_m, iw.x_end_m);
  print_verdicts(validation_verdicts(rep));
  std::printf("physics step, ms:");
  for (const auto& [name, dt] : rep.physics_dt_s) std::printf(" %s %g", name.c_str(), dt * 1e3);
  std::printf("\n");
  std::printf("lockstep real-time factor over the validation runs: %.1f (%.1f on CPU time)\n",
              rep.realtime_factor, rep.cpu_realtime_factor);
}

std::string run_validation(const ValidationOptions& o) {
  const ValidationReport rep = validate_against_thesis(o);
  if (o.verbose) print_validation_table(rep);
  return validation_json(rep);
}

}  // namespace polibot::sim
