// polibot-suspension-model: validation and studies with the analytical suspension model.
//   validate [--json FILE] [--geometry FILE] [--reference FILE]
//       our model, the thesis model and the real robot side by side for Tables 4.7-4.9
//   sweep --out DIR [--check]     Figs. 4.10-4.15: mass, track length, FSA length -> KPIs, T
//   compare-x --out DIR [--check] Figs. 4.17-4.18: step under the first road wheel, Polibot vs X
//   wall --out DIR [--check]      Fig. 4.9: pitch vs idler displacement on a vertical wall
//   reconstruct                   prints d1..d15, alpha1..alpha4 from the design choices
//   identify [--samples N] [--seed S] [--trends] [--json FILE] [--write-geometries DIR]
//       identifiability of the held-out tables: samples the undetermined design choices, keeps
//       every reconstruction that closes Table 4.7 and is physical, prints the spread of the
//       held-out error (Tables 4.8-4.9) over them
// Thesis numbers come from thesis-reference.json at run time (never retyped here).
// --check makes the command exit 1 when a thesis trend is not reproduced (used by make test).
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "polibot/core/resources.hpp"
#include "polibot/suspension/geometry.hpp"
#include "polibot/suspension/model.hpp"
#include "polibot/suspension/validation.hpp"
#include "polibot/suspension/xshaped.hpp"
#include "reconstruct.hpp"

using namespace polibot::suspension;

namespace {

constexpr double kRad2Deg = 180.0 / M_PI;

struct Args {
  std::string command;
  std::map<std::string, std::string> opt;
  bool flag(const std::string& k) const { return opt.count(k) > 0; }
  std::string get(const std::string& k, const std::string& def) const {
    auto it = opt.find(k);
    return it == opt.end() ? def : it->second;
  }
};

Args parse_args(int argc, char** argv) {
  Args a;
  if (argc > 1) a.command = argv[1];
  for (int i = 2; i < argc; ++i) {
    std::string k = argv[i];
    if (k.rfind("--", 0) != 0) throw std::runtime_error("unexpected argument " + k);
    k = k.substr(2);
    if (k == "check" || k == "trends") {
      a.opt[k] = "1";
    } else {
      if (i + 1 >= argc) throw std::runtime_error("--" + k + " needs a value");
      a.opt[k] = argv[++i];
    }
  }
  return a;
}

std::string default_reference() { return polibot::core::find_share("data/thesis-reference.json"); }

// Shortest decimal form of a table-key number (80 -> "80", 55 -> "55").
std::string fmt_number(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}

double rel_err_pct(double value, double ref) { return 100.0 * (value - ref) / ref; }

// ---------------------------------------------------------------- plotting (OpenCV drawing)
struct Series {
  std::string name;
  std::vector<double> x, y;
  cv::Scalar color;
  bool dashed = false;
};

void plot(const std::string& path, const std::string& title, const std::string& xlabel,
          const std::string& ylabel, const std::vector<Series>& series) {
  const int w = 720, h = 440, ml = 80, mr = 20, mt = 40, mb = 60;
  cv::Mat img(h, w, CV_8UC3, cv::Scalar(255, 255, 255));
  double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
  for (const auto& s : series)
    for (size_t i = 0; i < s.x.size(); ++i) {
      if (!std::isfinite(s.y[i])) continue;
      x0 = std::min(x0, s.x[i]);
      x1 = std::max(x1, s.x[i]);
      y0 = std::min(y0, s.y[i]);
      y1 = std::max(y1, s.y[i]);
    }
  if (!(x1 > x0)) x1 = x0 + 1;
  if (!(y1 > y0)) {
    y0 -= 0.5;
    y1 += 0.5;
  }
  const double pad = 0.05 * (y1 - y0);
  y0 -= pad;
  y1 += pad;
  auto px = [&](double x) { return ml + (x - x0) / (x1 - x0) * (w - ml - mr); };
  auto py = [&](double y) { return h - mb - (y - y0) / (y1 - y0) * (h - mt - mb); };
  cv::rectangle(img, {ml, mt}, {w - mr, h - mb}, cv::Scalar(0, 0, 0), 1);
  for (int k = 0; k <= 4; ++k) {
    const double xv = x0 + k * (x1 - x0) / 4, yv = y0 + k * (y1 - y0) / 4;
    char b[32];
    std::snprintf(b, sizeof b, "%.3g", xv);
    cv::putText(img, b, {static_cast<int>(px(xv)) - 20, h - mb + 20}, cv::FONT_HERSHEY_SIMPLEX,
                0.45, cv::Scalar(0, 0, 0));
    std::snprintf(b, sizeof b, "%.3g", yv);
    cv::putText(img, b, {5, static_cast<int>(py(yv)) + 5}, cv::FONT_HERSHEY_SIMPLEX, 0.45,
                cv::Scalar(0, 0, 0));
    cv::line(img, {static_cast<int>(px(xv)), mt}, {static_cast<int>(px(xv)), h - mb},
             cv::Scalar(225, 225, 225));
    cv::line(img, {ml, static_cast<int>(py(yv))}, {w - mr, static_cast<int>(py(yv))},
             cv::Scalar(225, 225, 225));
  }
  cv::putText(img, title, {ml, 25}, cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(0, 0, 0));
  cv::putText(img, xlabel, {w / 2 - 60, h - 15}, cv::FONT_HERSHEY_SIMPLEX, 0.5,
              cv::Scalar(0, 0, 0));
  cv::putText(img, ylabel, {ml + 5, mt + 15}, cv::FONT_HERSHEY_SIMPLEX, 0.45,
              cv::Scalar(80, 80, 80));
  int legend_y = mt + 35;
  for (const auto& s : series) {
    for (size_t i = 1; i < s.x.size(); ++i) {
      if (!std::isfinite(s.y[i]) || !std::isfinite(s.y[i - 1])) continue;
      if (s.dashed && (i % 2 == 0)) continue;
      cv::line(img, {static_cast<int>(px(s.x[i - 1])), static_cast<int>(py(s.y[i - 1]))},
               {static_cast<int>(px(s.x[i])), static_cast<int>(py(s.y[i]))}, s.color, 2,
               cv::LINE_AA);
    }
    for (size_t i = 0; i < s.x.size(); ++i)
      if (std::isfinite(s.y[i]))
        cv::circle(img, {static_cast<int>(px(s.x[i])), static_cast<int>(py(s.y[i]))}, 2, s.color,
                   -1);
    cv::putText(img, s.name, {w - mr - 200, legend_y}, cv::FONT_HERSHEY_SIMPLEX, 0.45, s.color);
    legend_y += 18;
  }
  cv::imwrite(path, img);
}

double var_of(const SuspensionSolution& s, const std::string& v) {
  if (v == "X_A_mm") return s.config.x_a_m * 1e3;
  if (v == "Z_A_mm") return s.config.z_a_m * 1e3;
  if (v == "theta_deg") return s.config.theta_rad * kRad2Deg;
  if (v == "theta1_deg") return s.config.joint_rad[0] * kRad2Deg;
  if (v == "theta2_deg") return s.config.joint_rad[1] * kRad2Deg;
  if (v == "theta3_deg") return s.config.joint_rad[2] * kRad2Deg;
  if (v == "theta4_deg") return s.config.joint_rad[3] * kRad2Deg;
  throw std::runtime_error("unknown variable " + v);
}

int cmd_validate(const Args& a) {
  const PolibotGeometry g = load_geometry(a.get("geometry", default_geometry_path()));
  const std::string ref_path = a.get("reference", default_reference());
  const YAML::Node ref = YAML::LoadFile(ref_path);
  double payload_kg = 0.0, obstacle_m = 0.0;  // experiment inputs, from the table key names
  validation_inputs_from_reference(ref_path, payload_kg, obstacle_m);
  const ValidationScenarios s = run_validation_scenarios(g, payload_kg, obstacle_m);
  std::ostringstream js;
  js.setf(std::ios::fixed);
  js.precision(4);
  struct Row {
    std::string table, kase, var;
    double ours, thesis, real;
    bool ok;
  };
  std::vector<Row> rows;
  const YAML::Node t47 = ref["table_4_7_static"];
  for (size_t i = 0; i < t47["variables"].size(); ++i) {
    const std::string v = t47["variables"][i].as<std::string>();
    rows.push_back({"4.7", "static", v, var_of(s.baseline, v),
                    t47["analytical_model"][i].as<double>(), t47["real_robot"][i].as<double>(),
                    s.baseline.ok()});
  }
  const YAML::Node t48 = ref["table_4_8_payload_" + fmt_number(payload_kg) + "kg"];
  for (const char* v : {"Z_A_mm", "theta_deg"})
    rows.push_back({"4.8", "payload_" + fmt_number(payload_kg) + "kg", v, var_of(s.payload, v),
                    t48[v]["analytical_model"].as<double>(), t48[v]["real_robot"].as<double>(),
                    s.payload.ok()});
  const YAML::Node t49 = ref["table_4_9_obstacle_" + fmt_number(obstacle_m * 1e3) + "mm"];
  for (const char* kase : {"under_W3", "under_W6"})
    for (const char* v : {"Z_A_mm", "theta_deg"})
      rows.push_back({"4.9", kase, v,
                      var_of(std::string(kase) == "under_W3" ? s.obstacle_w3 : s.obstacle_w6, v),
                      t49[kase][v]["analytical_model"].as<double>(),
                      t49[kase][v]["real_robot"].as<double>(),
                      std::string(kase) == "under_W3" ? s.obstacle_w3.ok() : s.obstacle_w6.ok()});
  double base_ours = 0, base_thesis = 0, ho_ours = 0, ho_thesis = 0;
  int nb = 0, nh = 0;
  bool all_ok = true;
  std::printf("%-5s %-13s %-11s %10s %10s %10s %9s %9s\n", "table", "case", "variable", "ours",
              "thesis", "real", "err_ours%", "err_th%");
  for (const auto& r : rows) {
    const double eo = rel_err_pct(r.ours, r.real), et = rel_err_pct(r.thesis, r.real);
    std::printf("%-5s %-13s %-11s %10.2f %10.2f %10.2f %9.1f %9.1f%s\n", r.table.c_str(),
                r.kase.c_str(), r.var.c_str(), r.ours, r.thesis, r.real, eo, et,
                r.ok ? "" : "  (solver failed)");
    all_ok = all_ok && r.ok;
    if (r.table == "4.7") {
      base_ours += std::fabs(eo);
      base_thesis += std::fabs(et);
      ++nb;
    } else {
      ho_ours += std::fabs(eo);
      ho_thesis += std::fabs(et);
      ++nh;
    }
  }
  base_ours /= nb;
  base_thesis /= nb;
  ho_ours /= nh;
  ho_thesis /= nh;
  std::printf("baseline (Table 4.7) mean |rel err| vs real: ours %.2f %%, thesis model %.2f %%\n",
              base_ours, base_thesis);
  std::printf(
      "held-out (Tables 4.8-4.9, Z_A and theta) mean |rel err| vs real: ours %.2f %%, "
      "thesis model %.2f %%\n",
      ho_ours, ho_thesis);
  // JSON: tables.<table>.<case>.<var>.{ours, thesis_model, real, ...}
  js << "{\n  \"tables\": {\n";
  std::string last_table, last_case;
  for (size_t i = 0; i < rows.size(); ++i) {
    const Row& r = rows[i];
    if (r.table != last_table) {
      if (!last_table.empty()) js << "\n      }\n    },\n";
      js << "    \"" << r.table << "\": {\n      \"" << r.kase << "\": {\n";
      last_table = r.table;
      last_case = r.kase;
    } else if (r.kase != last_case) {
      js << "\n      },\n      \"" << r.kase << "\": {\n";
      last_case = r.kase;
    } else {
      js << ",\n";
    }
    js << "        \"" << r.var << "\": {\"ours\": " << r.ours << ", \"thesis_model\": " << r.thesis
       << ", \"real\": " << r.real
       << ", \"ours_rel_err_vs_real_pct\": " << rel_err_pct(r.ours, r.real)
       << ", \"thesis_rel_err_vs_real_pct\": " << rel_err_pct(r.thesis, r.real)
       << ", \"solved\": " << (r.ok ? "true" : "false") << "}";
  }
  js << "\n      }\n    }\n  },\n";
  js << "  \"baseline_mean_rel_err_vs_real_pct\": " << base_ours << ",\n";
  js << "  \"thesis_model_baseline_mean_rel_err_vs_real_pct\": " << base_thesis << ",\n";
  js << "  \"heldout_mean_rel_err_vs_real_pct\": " << ho_ours << ",\n";
  js << "  \"thesis_model_heldout_mean_rel_err_vs_real_pct\": " << ho_thesis << ",\n";
  js << "  \"all_solved\": " << (all_ok ? "true" : "false") << "\n}\n";
  if (a.flag("json")) {
    std::ofstream f(a.get("json", ""));
    f << js.str();
    if (!f) throw std::runtime_error("cannot write " + a.get("json", ""));
  }
  return all_ok ? 0 : 1;
}

// ---------------------------------------------------------------- sweeps (Figs. 4.10-4.15)
struct SweepPoint {
  double param;
  SuspensionSolution s;
};

std::vector<SweepPoint> sweep(
    const PolibotGeometry& g0, const std::vector<double>& values,
    const std::function<void(PolibotGeometry&, ModelInputs&, double)>& set) {
  // March outwards from the point nearest to the nominal value (warm starts on both sides).
  std::vector<SweepPoint> out(values.size());
  FlatTerrain flat;
  SuspensionModel m(g0);
  ModelInputs in0;
  in0.terrain = &flat;
  const SuspensionSolution base = m.solve(in0);
  size_t i0 = 0;
  for (size_t i = 0; i < values.size(); ++i)
    if (std::fabs(values[i] - 1.0) < std::fabs(values[i0] - 1.0)) i0 = i;
  for (int dir = -1; dir <= 1; dir += 2) {
    ModelVector x = SuspensionModel::pack(base);
    for (long i = static_cast<long>(i0); i >= 0 && i < static_cast<long>(values.size()); i += dir) {
      PolibotGeometry g = g0;
      ModelInputs in = in0;
      set(g, in, values[i]);
      SuspensionModel mi(g);
      SuspensionSolution s = mi.solve(in, &x);
      if (s.ok()) x = SuspensionModel::pack(s);
      out[i] = {values[i], s};
    }
  }
  return out;
}

std::vector<double> linspace(double a, double b, int n) {
  std::vector<double> v;
  for (int i = 0; i < n; ++i) v.push_back(a + (b - a) * i / (n - 1));
  return v;
}

// Non-decreasing (sign +1) / non-increasing (-1) within tol (model noise on plateaus).
bool monotone(const std::vector<SweepPoint>& pts,
              const std::function<double(const SuspensionSolution&)>& f, int sign,
              double tol = 1e-9) {
  for (size_t i = 1; i < pts.size(); ++i)
    if (pts[i].s.ok() && pts[i - 1].s.ok() && sign * (f(pts[i].s) - f(pts[i - 1].s)) < -tol)
      return false;
  return true;
}

void write_sweep(const std::string& dir, const std::string& name, const std::string& xlabel,
                 const std::vector<SweepPoint>& pts) {
  std::ofstream f(dir + "/" + name + ".csv");
  f << xlabel << ",theta_deg,n_contact,sigma_N,T1_N,T2_N,solved\n";
  Series th{"theta [deg]", {}, {}, cv::Scalar(0, 0, 0)}, nc{"n_cont", {}, {}, cv::Scalar(0, 0, 0)},
      sg{"sigma_N", {}, {}, cv::Scalar(0, 0, 0)}, tt{"T [N]", {}, {}, cv::Scalar(0, 0, 200)};
  for (const auto& p : pts) {
    f << p.param << "," << p.s.config.theta_rad * kRad2Deg << "," << p.s.n_contact << ","
      << p.s.sigma_n << "," << p.s.t1_n << "," << p.s.t2_n << "," << (p.s.ok() ? 1 : 0) << "\n";
    const double nan = std::nan("");
    th.x.push_back(p.param);
    th.y.push_back(p.s.ok() ? p.s.config.theta_rad * kRad2Deg : nan);
    nc.x.push_back(p.param);
    nc.y.push_back(p.s.ok() ? p.s.n_contact : nan);
    sg.x.push_back(p.param);
    sg.y.push_back(p.s.ok() ? p.s.sigma_n : nan);
    tt.x.push_back(p.param);
    tt.y.push_back(p.s.ok() ? p.s.t2_n : nan);
  }
  plot(dir + "/" + name + "_theta.png", name + ": pitch", xlabel, "theta [deg]", {th});
  plot(dir + "/" + name + "_ncont.png", name + ": wheels in contact", xlabel, "n_cont", {nc});
  plot(dir + "/" + name + "_sigma.png", name + ": sigma_N (Eq. 4.1)", xlabel, "sigma_N", {sg});
  plot(dir + "/" + name + "_tension.png", name + ": track tension", xlabel, "T [N]", {tt});
}

// The three sweeps of Figs. 4.10-4.15 (relative ranges read like the thesis figures).
struct SweepSet {
  std::vector<SweepPoint> mass, track, fsa;
};
SweepSet run_sweeps(const PolibotGeometry& g) {
  SweepSet s;
  s.mass = sweep(g, linspace(0.8, 1.8, 21), [](PolibotGeometry& gg, ModelInputs& in, double f) {
    in.side_load_n = f * gg.side_weight_n();
  });
  s.track = sweep(g, linspace(0.997, 1.003, 25),
                  [](PolibotGeometry& gg, ModelInputs&, double f) { gg.track_length_m *= f; });
  s.fsa = sweep(g, linspace(0.985, 1.015, 31),
                [](PolibotGeometry& gg, ModelInputs&, double f) { gg.d_m[11] *= f; });
  return s;
}

// The section 4.2.2 trend statements checked on a sweep set.
struct TrendResult {
  struct Check {
    const char* what;
    bool ok;
  };
  std::vector<Check> checks;
  bool pass = true;
  double mass_t0 = std::nan("");                 // mass factor where the track tension vanishes
  double track_lift = std::nan("");              // track factor where n_cont first drops below 4
  double fsa_lift = std::nan("");                // d11 factor where n_cont first drops below 4
  std::string track_lifted, fsa_lifted;          // which wheels lift there ("W6 ", ...)
  double pitch_change_20pct_deg = std::nan("");  // theta(1.2 m) - theta(m)
};
TrendResult evaluate_trends(const SweepSet& s) {
  auto theta = [](const SuspensionSolution& x) { return x.config.theta_rad; };
  auto tension = [](const SuspensionSolution& x) { return x.t2_n; };
  auto all_ok = [](const std::vector<SweepPoint>& v) {
    for (const auto& p : v)
      if (!p.s.ok()) return false;
    return true;
  };
  auto first_below4 = [](const std::vector<SweepPoint>& v, int dir) {
    // parameter where n_cont first drops below 4 marching from the nominal in direction dir
    double best = std::nan("");
    for (const auto& p : v)
      if (p.s.ok() && p.s.n_contact < 4 && dir * (p.param - 1.0) > 0)
        if (!std::isfinite(best) || std::fabs(p.param - 1.0) < std::fabs(best - 1.0))
          best = p.param;
    return best;
  };
  auto lifted = [](const std::vector<SweepPoint>& v, double param) {  // wheels with N_i <= 0.5 N
    std::string w;
    for (const auto& p : v)
      if (p.param == param)
        for (int i = 0; i < 4; ++i)
          if (p.s.normal_n[i] <= 0.5) w += "W" + std::to_string(i + 3) + " ";
    return w.empty() ? std::string("none") : w;
  };
  TrendResult t;
  for (const auto& p : s.mass)
    if (p.param > 1.0 && p.s.ok() && p.s.t2_n <= 0.0) {
      t.mass_t0 = p.param;
      break;
    }
  auto nearest = [](const std::vector<SweepPoint>& v, double param) -> const SweepPoint* {
    const SweepPoint* best = nullptr;
    for (const auto& p : v)
      if (!best || std::fabs(p.param - param) < std::fabs(best->param - param)) best = &p;
    return best;
  };
  {
    const SweepPoint* m0 = nearest(s.mass, 1.0);
    const SweepPoint* m20 = nearest(s.mass, 1.2);
    if (m0 && m20 && m0->s.ok() && m20->s.ok())
      t.pitch_change_20pct_deg = (m20->s.config.theta_rad - m0->s.config.theta_rad) * kRad2Deg;
  }
  t.track_lift = first_below4(s.track, -1);
  t.fsa_lift = first_below4(s.fsa, +1);
  t.track_lifted = lifted(s.track, t.track_lift);
  t.fsa_lifted = lifted(s.fsa, t.fsa_lift);
  const auto& track = s.track;
  t.checks = {
      {"all sweep points solved", all_ok(s.mass) && all_ok(s.track) && all_ok(s.fsa)},
      {"mass up -> pitch down (Fig. 4.10)", monotone(s.mass, theta, -1)},
      // "an increase of 20% in robot mass causes a reduction of only half a degree in pitch"
      {"+20 % mass lowers the pitch by about half a degree (0.25-0.75 deg)",
       t.pitch_change_20pct_deg < -0.25 && t.pitch_change_20pct_deg > -0.75},
      {"mass up -> track tension down (Fig. 4.11)", monotone(s.mass, tension, -1)},
      {"track tension vanishes at a mass increase of 30-100 % (Fig. 4.11: ~65 %)",
       std::isfinite(t.mass_t0) && t.mass_t0 > 1.3 && t.mass_t0 < 2.0},
      // Thesis: "a reduction of track length ... increase[s] the tension" (Fig. 4.12).
      {"shorter track -> higher tension (Fig. 4.12)",
       track.front().s.t2_n > track[track.size() / 2].s.t2_n + 1.0 &&
           monotone(std::vector<SweepPoint>(track.begin(), track.begin() + track.size() / 2 + 1),
                    tension, -1, 0.5)},
      {"FSA length up -> tension up (Fig. 4.13)", monotone(s.fsa, tension, +1)},
      {"shorter track lifts a wheel (Fig. 4.14)", std::isfinite(t.track_lift)},
      {"longer FSA lifts a wheel (Fig. 4.15)", std::isfinite(t.fsa_lift)},
  };
  for (const auto& c : t.checks) t.pass = t.pass && c.ok;
  return t;
}

int cmd_sweep(const Args& a) {
  const PolibotGeometry g = load_geometry(a.get("geometry", default_geometry_path()));
  const std::string dir = a.get("out", ".");
  std::filesystem::create_directories(dir);
  const SweepSet s = run_sweeps(g);
  write_sweep(dir, "mass", "mass_factor", s.mass);
  write_sweep(dir, "track_length", "track_length_factor", s.track);
  write_sweep(dir, "fsa_length", "d11_factor", s.fsa);
  const TrendResult t = evaluate_trends(s);
  std::printf(
      "tension vanishes at mass factor %.3f; n_cont < 4 from track factor %.4f (lifted: %s), "
      "d11 factor %.4f (lifted: %s); the thesis lifts W6; +20 %% mass: %+.2f deg\n",
      t.mass_t0, t.track_lift, t.track_lifted.c_str(), t.fsa_lift, t.fsa_lifted.c_str(),
      t.pitch_change_20pct_deg);
  for (const auto& c : t.checks) std::printf("[%s] %s\n", c.ok ? "ok" : "FAIL", c.what);
  std::printf("CSV and PNG written to %s\n", dir.c_str());
  return (a.flag("check") && !t.pass) ? 1 : 0;
}

// ---------------------------------------------------------------- compare-x (Figs. 4.17-4.18)
int cmd_compare_x(const Args& a) {
  const PolibotGeometry g = load_geometry(a.get("geometry", default_geometry_path()));
  const YAML::Node ref = YAML::LoadFile(a.get("reference", default_reference()));
  const YAML::Node xs = ref["xshaped_comparison_section_4_2_3"];
  const double thesis_vanish =
      xs["xshaped_tension_vanishes_at_fraction_of_wheel_radius"].as<double>();
  const std::string dir = a.get("out", ".");
  std::filesystem::create_directories(dir);
  const double r = g.wheel_radius_m[3];
  // Polibot
  SuspensionModel m(g);
  FlatTerrain flat;
  ModelInputs in;
  in.terrain = &flat;
  const SuspensionSolution base = m.solve(in);
  const ThesisPoints pb = thesis_frame_points(g, base.config);
  const double half = 0.5 * (pb[kPointK].x - pb[kPointP].x);
  // X-shaped: same wheelbase, radius, load, spring law; track length matched to Polibot's
  // initial tension (section 4.2.3).
  XShapedParams xp;
  xp.wheel_radius_m = r;
  xp.first_to_last_m = g.first_to_last_road_wheel_m;
  xp.side_load_n = g.side_weight_n();
  XShapedModel xm(xp);
  if (!base.ok() || !xm.calibrate_track_length(base.t2_n))
    throw std::runtime_error("compare-x: baseline of either model does not solve");
  std::ofstream f(dir + "/compare_x.csv");
  f << "step_mm,fraction_of_radius,polibot_theta_deg,polibot_ncont,polibot_sigmaN,polibot_T_N,"
       "xshaped_theta_deg,xshaped_ncont,xshaped_sigmaN,xshaped_T_N\n";
  Series pT{"Polibot (solid)", {}, {}, cv::Scalar(0, 0, 0)},
      xT{"X-shaped (dashed)", {}, {}, cv::Scalar(0, 0, 0), true};
  Series pS = pT, xS = xT, pN = pT, xN = xT, pTh = pT, xTh = xT;
  ModelVector x = SuspensionModel::pack(base);
  XShapedModel::Vector xv = xm.initial_guess();
  {
    FlatTerrain fl;
    xm.solve(fl, 0.0, nullptr, &xv);
  }
  double x_vanish = std::nan("");
  double polibot_min_t = 1e300;
  bool polibot_all4 = true, all_ok = true;
  const double xs_step = (xp.first_to_last_m / 3.0) * 0.5;
  for (int k = 0; k <= 26; ++k) {
    const double h = r * k / 26.0;
    BoxObstacleTerrain step_p(-half, half, h);
    ModelInputs ik = in;
    ik.terrain = &step_p;
    const SuspensionSolution s = m.solve(ik, &x);
    if (s.ok()) x = SuspensionModel::pack(s);
    all_ok = all_ok && s.ok();
    BoxObstacleTerrain step_x(-xs_step, xs_step, h);
    const XShapedSolution q = xm.solve(step_x, 0.0, &xv, &xv);
    if (!std::isfinite(x_vanish) && q.converged && q.tension_n <= 0.0) x_vanish = h / r;
    polibot_min_t = std::min(polibot_min_t, s.t2_n);
    polibot_all4 = polibot_all4 && s.n_contact == 4;
    const double frac = h / r;
    f << h * 1e3 << "," << frac << "," << s.config.theta_rad * kRad2Deg << "," << s.n_contact << ","
      << s.sigma_n << "," << s.t2_n << "," << q.theta_rad * kRad2Deg << "," << q.n_contact << ","
      << q.sigma_n << "," << q.tension_n << "\n";
    // Like the thesis figures, the X-shaped curves stop where its tension vanishes.
    const bool x_valid = q.converged && !(std::isfinite(x_vanish) && frac > x_vanish);
    const double nan = std::nan("");
    for (auto* sr : {&pT, &pS, &pN, &pTh}) sr->x.push_back(frac);
    for (auto* sr : {&xT, &xS, &xN, &xTh}) sr->x.push_back(frac);
    pT.y.push_back(s.t2_n);
    pS.y.push_back(s.sigma_n);
    pN.y.push_back(s.n_contact);
    pTh.y.push_back(s.config.theta_rad * kRad2Deg);
    xT.y.push_back(x_valid ? q.tension_n : nan);
    xS.y.push_back(x_valid ? q.sigma_n : nan);
    xN.y.push_back(x_valid ? q.n_contact : nan);
    xTh.y.push_back(x_valid ? q.theta_rad * kRad2Deg : nan);
  }
  plot(dir + "/compare_x_tension.png", "Fig. 4.18: track tension", "step height / wheel radius",
       "T [N]", {pT, xT});
  plot(dir + "/compare_x_sigma.png", "Fig. 4.17: sigma_N", "step height / wheel radius", "sigma_N",
       {pS, xS});
  plot(dir + "/compare_x_ncont.png", "Fig. 4.17: wheels in contact", "step height / wheel radius",
       "n_cont", {pN, xN});
  plot(dir + "/compare_x_theta.png", "Fig. 4.17: pitch", "step height / wheel radius",
       "theta [deg]", {pTh, xTh});
  std::printf("X-shaped tension vanishes at %.3f of the wheel radius (thesis: %.2f)\n", x_vanish,
              thesis_vanish);
  std::printf("Polibot: minimum tension %.1f N over 0..1 r, all four wheels in contact: %s\n",
              polibot_min_t, polibot_all4 ? "yes" : "no");
  const bool pass = all_ok && std::isfinite(x_vanish) &&
                    std::fabs(x_vanish - thesis_vanish) <= 0.15 && polibot_min_t > 0.0;
  std::printf(
      "[%s] X-shaped tension vanishes within 0.15 r of the thesis value; Polibot's stays > 0\n",
      pass ? "ok" : "FAIL");
  return (a.flag("check") && !pass) ? 1 : 0;
}

// ---------------------------------------------------------------- wall (Fig. 4.9)
int cmd_wall(const Args& a) {
  const PolibotGeometry g = load_geometry(a.get("geometry", default_geometry_path()));
  const YAML::Node ref = YAML::LoadFile(a.get("reference", default_reference()));
  const double stop_deg = ref["wall_climb_fig_4_9"]["experiment_stopped_at_pitch_deg"].as<double>();
  const std::string dir = a.get("out", ".");
  std::filesystem::create_directories(dir);
  SuspensionModel m(g);
  FlatTerrain flat;
  ModelInputs in;
  in.terrain = &flat;
  const SuspensionSolution base = m.solve(in);
  if (!base.ok()) throw std::runtime_error("wall: baseline does not solve");
  const ThesisPoints pb = thesis_frame_points(g, base.config);
  ModelInputs w = in;
  w.wall_x_m = pb[kPointO].x - g.wheel_radius_m[2];  // the wall touches the idler at rest
  const double z0 = pb[kPointO].z;
  ModelVector x = SuspensionModel::pack(base);
  std::ofstream f(dir + "/wall.csv");
  f << "idler_rise_mm,theta_deg,n_ground_contact,wall_normal_N,solved\n";
  Series th{"model", {}, {}, cv::Scalar(0, 0, 200)};
  double reached = std::nan(""), lost = std::nan("");
  bool monotonic = true;
  double prev = 1e9;
  int solved = 0, n = 0;
  for (double rise = 0.0; rise <= 0.80001; rise += 0.01) {
    w.wall_idler_z_m = z0 + rise;
    const SuspensionSolution s = m.solve(w, &x);
    ++n;
    if (!s.ok()) break;
    ++solved;
    x = SuspensionModel::pack(s);
    const double deg = s.config.theta_rad * kRad2Deg;
    int ground = 0;
    for (int i = 1; i < 4; ++i) ground += s.normal_n[i] > 1e-3 * g.side_weight_n();
    f << rise * 1e3 << "," << deg << "," << ground << "," << s.normal_n[0] << ",1\n";
    if (s.normal_n[0] < 0.0 && !std::isfinite(lost)) lost = rise;
    th.x.push_back(rise * 1e3);
    th.y.push_back(deg);
    if (deg > prev + 1e-6) monotonic = false;
    prev = deg;
    if (!std::isfinite(reached) && deg <= stop_deg) reached = rise;
  }
  plot(dir + "/wall_pitch.png", "Fig. 4.9: wall climb", "idler W2 vertical displacement [mm]",
       "pitch [deg]", {th});
  std::printf(
      "wall: %d/%d checkpoints solved; pitch %.1f deg reached at %.0f mm of idler rise; "
      "wall normal force < 0 (contact would be lost) from %.0f mm\n",
      solved, n, stop_deg, reached * 1e3, lost * 1e3);
  // The experiment stopped at the stop pitch; our model loses the wall contact (wall normal force
  // turns negative) or stops converging before that (reported, see the final report).
  const bool pass = monotonic && solved >= 10 && prev < -20.0;
  std::printf("[%s] pitch decreases monotonically over the solved range (down to %.1f deg)%s\n",
              pass ? "ok" : "FAIL", prev, std::isfinite(reached) ? "" : "; stop pitch NOT reached");
  return (a.flag("check") && !pass) ? 1 : 0;
}

int cmd_reconstruct(const Args& a) {
  PolibotGeometry base = load_geometry(a.get("geometry", default_geometry_path()));
  polibot::suspension_tool::DesignChoices dc;
  const PolibotGeometry g = polibot::suspension_tool::reconstruct(base, dc);
  std::printf("%s", polibot::suspension_tool::geometry_yaml_blocks(g).c_str());
  check_geometry_consistency(g, "reconstructed");
  return 0;
}

// Mean |relative error| (%) of Z_A and theta vs the real robot over Tables 4.8-4.9 (6 values).
double heldout_error_pct(const ValidationScenarios& s, const YAML::Node& ref, double payload_kg,
                         double obstacle_m) {
  const YAML::Node t48 = ref["table_4_8_payload_" + fmt_number(payload_kg) + "kg"];
  const YAML::Node t49 = ref["table_4_9_obstacle_" + fmt_number(obstacle_m * 1e3) + "mm"];
  double sum = 0.0;
  for (const char* v : {"Z_A_mm", "theta_deg"}) {
    sum += std::fabs(rel_err_pct(var_of(s.payload, v), t48[v]["real_robot"].as<double>()));
    sum += std::fabs(
        rel_err_pct(var_of(s.obstacle_w3, v), t49["under_W3"][v]["real_robot"].as<double>()));
    sum += std::fabs(
        rel_err_pct(var_of(s.obstacle_w6, v), t49["under_W6"][v]["real_robot"].as<double>()));
  }
  return sum / 6.0;
}

// A geometry file for g: the base file with its dimensions, angles, idler radius and calibration
// pretension replaced (the other keys as in the base), for runs of other tools on that geometry.
void write_geometry_file(const std::string& base_path, const PolibotGeometry& g,
                         const std::string& out) {
  YAML::Node n = YAML::LoadFile(base_path);
  for (int i = 1; i <= 15; ++i) n["dimensions_mm"]["d" + std::to_string(i)] = g.d_m[i] * 1e3;
  for (int i = 1; i <= 4; ++i)
    n["angles_deg"]["alpha" + std::to_string(i)] = g.alpha_rad[i] * kRad2Deg;
  n["wheel_radius_mm"]["r2"] = g.wheel_radius_m[2] * 1e3;
  n["calibration"]["pretension_n"] = g.calibration_pretension_n;
  YAML::Emitter e;
  e.SetDoublePrecision(9);
  e << n;
  std::ofstream f(out);
  f << "# Written by polibot-suspension-model identify --write-geometries: one geometry of the\n"
       "# family that closes Table 4.7 (Fig. A.1 is not in the thesis).\n"
    << e.c_str() << "\n";
  if (!f) throw std::runtime_error("cannot write " + out);
}

// The spread of held-out errors over a set of geometries (identify): count, count <= 5 %, and
// the min, p10, median, p90 and max (%; -1 when empty).
struct ErrorSpread {
  size_t n = 0;
  long within = 0;
  double q[5] = {-1, -1, -1, -1, -1};
};
ErrorSpread error_spread(std::vector<double> v) {
  ErrorSpread r;
  std::sort(v.begin(), v.end());
  r.n = v.size();
  r.within = std::count_if(v.begin(), v.end(), [](double e) { return e <= 5.0; });
  const double qs[5] = {0.0, 0.1, 0.5, 0.9, 1.0};
  if (!v.empty())
    for (int i = 0; i < 5; ++i) r.q[i] = v[static_cast<size_t>(qs[i] * (v.size() - 1))];
  return r;
}
void print_spread(const char* name, const ErrorSpread& r) {
  if (r.n == 0) {
    std::printf("  %-28s     0 geometries\n", name);
    return;
  }
  std::printf(
      "  %-28s %5zu geometries: held-out mean |rel err| vs real min %.2f %%, p10 %.2f %%, "
      "median %.2f %%, p90 %.2f %%, max %.2f %%; %ld <= 5 %%\n",
      name, r.n, r.q[0], r.q[1], r.q[2], r.q[3], r.q[4], r.within);
}
void put_spread(std::ostream& js, const char* key, const ErrorSpread& r) {
  const char* names[] = {"min", "p10", "median", "p90", "max"};
  js << ", \"" << key << "\": {\"n\": " << r.n << ", \"within_5pct\": " << r.within;
  for (int i = 0; i < 5; ++i) js << ", \"" << names[i] << "_pct\": " << r.q[i];
  js << "}";
}

// A geometry's front spring "works" at rest when it is at least this far in from its top-out
// (5 mm = 60 N above the preload at 12 N/mm; the shipped reconstruction's S3 is 0.4 mm in):
// issue 15's ride diagnosis.
constexpr double kS3WorkingMm = 5.0;

// min / p10 / median / p90 / max of a spring travel over the kept geometries, mm (the quantiles
// of error_spread), and how many are at least kS3WorkingMm in.
void print_travel(const char* name, const std::vector<double>& v) {
  if (v.empty()) return;
  const ErrorSpread r = error_spread(v);
  const long working =
      std::count_if(v.begin(), v.end(), [](double x) { return x >= kS3WorkingMm; });
  std::printf(
      "  %-28s %5zu geometries: min %.2f, p10 %.2f, median %.2f, p90 %.2f, max %.2f; %ld >= %.0f "
      "mm\n",
      name, r.n, r.q[0], r.q[1], r.q[2], r.q[3], r.q[4], working, kS3WorkingMm);
}

// The undetermined Fig. A.1 design choices are drawn uniformly from wide mechanical ranges; each
// draw is reconstructed (loops and springs closed at the measured Table 4.7 baseline, as for the
// shipped file) and kept when the geometry check passes, all four validation scenarios solve
// and the baseline track tension is positive with four wheels down. The spread of the held-out
// error over the kept geometries says how much Table 4.7 determines Tables 4.8-4.9.
int cmd_identify(const Args& a) {
  const std::string base_path = a.get("geometry", default_geometry_path());
  const PolibotGeometry base = load_geometry(base_path);
  const std::string ref_path = a.get("reference", default_reference());
  const YAML::Node ref = YAML::LoadFile(ref_path);
  // --write-geometries DIR: every kept (physical) geometry as DIR/geometry_<n>.yaml.
  const std::string write_dir = a.flag("write-geometries") ? a.get("write-geometries", "") : "";
  if (!write_dir.empty()) std::filesystem::create_directories(write_dir);
  double payload_kg = 0.0, obstacle_m = 0.0;
  validation_inputs_from_reference(ref_path, payload_kg, obstacle_m);
  const long samples = std::stol(a.get("samples", "4000"));
  const unsigned seed = static_cast<unsigned>(std::stoul(a.get("seed", "1")));
  if (samples < 1 || samples > 10000000) throw std::runtime_error("--samples must be 1..1e7");
  struct Range {
    const char* name;
    double lo, hi;
  };
  // mm, deg, -, N: hinge depths below A, FSA hinge ahead of A, spring mounts, idler, pretension.
  const Range ranges[] = {{"bogie_hinge_depth_mm", 140, 230},
                          {"arm_hinge_depth_mm", 80, 175},
                          {"fsa_hinge_ahead_mm", 150, 320},
                          {"alpha3_deg", 20, 110},
                          {"d1_mm", 40, 260},
                          {"d3_mm", 0, 80},
                          {"d14_mm", -100, 160},
                          {"alpha2_deg", -60, 60},
                          {"bogie_load_share", 0.35, 0.65},
                          {"r2_mm", 30, 70},
                          {"pretension_n", 10, 200}};
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  // --trends: also keep the subsets that pass every section 4.2.2 trend check of `sweep`
  // (Table 4.6 springs, as the thesis model), and of those the ones lifting W6 as the thesis does.
  const bool trends = a.flag("trends");
  std::vector<double> errors, trend_errors, w6_errors;
  // The front spring's working travel (issue 15: in the shipped reconstruction S3 sits 0.4 mm
  // from its top-out at rest, so the front arm hardly works): S3's compression past the top-out
  // (L_max - L_3, mm) at the baseline and with the obstacle under W3, per kept geometry.
  std::vector<double> s3_rest_mm, s3_w3_mm, s3_working_errors;
  long reconstructed = 0;
  for (long k = 0; k < samples; ++k) {
    double v[11];
    for (int i = 0; i < 11; ++i) v[i] = ranges[i].lo + (ranges[i].hi - ranges[i].lo) * unit(rng);
    polibot::suspension_tool::DesignChoices dc;
    dc.bogie_hinge_depth_mm = v[0];
    dc.arm_hinge_depth_mm = v[1];
    dc.fsa_hinge_ahead_mm = v[2];
    dc.alpha3_deg = v[3];
    dc.d1_mm = v[4];
    dc.d3_mm = v[5];
    dc.d14_mm = v[6];
    dc.alpha2_deg = v[7];
    dc.bogie_load_share = v[8];
    // Hinges below the spring mounts, the FSA hinge ahead of the S3 mount.
    if (dc.arm_hinge_depth_mm >= dc.bogie_hinge_depth_mm - 5.0 ||
        dc.d3_mm >= dc.arm_hinge_depth_mm - 5.0 || dc.d1_mm >= dc.fsa_hinge_ahead_mm - 5.0)
      continue;
    PolibotGeometry b = base;
    b.wheel_radius_m[2] = 1e-3 * v[9];
    b.calibration_pretension_n = v[10];
    PolibotGeometry g;
    try {
      g = polibot::suspension_tool::reconstruct(b, dc);
      check_geometry_consistency(g, "sample");
    } catch (const std::exception&) {
      continue;  // no closure for this draw
    }
    ++reconstructed;
    const ValidationScenarios s = run_validation_scenarios(g, payload_kg, obstacle_m);
    if (!s.all_ok() || !(s.baseline.t2_n > 0.0) || s.baseline.n_contact < 4) continue;
    const double e = heldout_error_pct(s, ref, payload_kg, obstacle_m);
    errors.push_back(e);
    const double lmax3 = g.spring[2].l_max_m;
    s3_rest_mm.push_back(1e3 * (lmax3 - s.baseline.spring_length_m[2]));
    s3_w3_mm.push_back(1e3 * (lmax3 - s.obstacle_w3.spring_length_m[2]));
    if (s3_rest_mm.back() >= kS3WorkingMm) s3_working_errors.push_back(e);
    if (!write_dir.empty())
      write_geometry_file(base_path, g,
                          write_dir + "/geometry_" + std::to_string(errors.size()) + ".yaml");
    if (trends) {
      const TrendResult t = evaluate_trends(run_sweeps(g));
      if (t.pass) {
        trend_errors.push_back(e);
        if (t.track_lifted == "W6 " && t.fsa_lifted == "W6 ") w6_errors.push_back(e);
      }
    }
  }
  const ValidationScenarios shipped_s = run_validation_scenarios(base, payload_kg, obstacle_m);
  const double shipped = heldout_error_pct(shipped_s, ref, payload_kg, obstacle_m);
  const ErrorSpread all = error_spread(errors), tr = error_spread(trend_errors),
                    w6 = error_spread(w6_errors);
  std::printf(
      "identify: %ld draws, %ld reconstructed (close Table 4.7); shipped geometry %.2f %%\n",
      samples, reconstructed, shipped);
  print_spread("physical", all);
  std::printf(
      "  shipped geometry: S3 %.2f mm in from its top-out at rest, %.2f mm with the W3 obstacle\n",
      1e3 * (base.spring[2].l_max_m - shipped_s.baseline.spring_length_m[2]),
      1e3 * (base.spring[2].l_max_m - shipped_s.obstacle_w3.spring_length_m[2]));
  print_travel("S3 compression at rest, mm", s3_rest_mm);
  print_travel("S3 compression, W3 obstacle", s3_w3_mm);
  const ErrorSpread s3w = error_spread(s3_working_errors);
  print_spread("+ S3 >= 5 mm in at rest", s3w);
  if (trends) {
    print_spread("+ all 4.2.2 trend checks", tr);
    print_spread("+ W6 lifts (as the thesis)", w6);
  }
  if (a.flag("json")) {
    std::ofstream js(a.get("json", ""));
    js << "{\"samples\": " << samples << ", \"seed\": " << seed
       << ", \"reconstructed\": " << reconstructed << ", \"shipped_pct\": " << shipped;
    put_spread(js, "physical", all);
    put_spread(js, "s3_working", s3w);
    if (trends) {
      put_spread(js, "trend_consistent", tr);
      put_spread(js, "trend_consistent_w6", w6);
    }
    js << "}\n";
    if (!js) throw std::runtime_error("cannot write " + a.get("json", ""));
  }
  return errors.empty() ? 1 : 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const Args a = parse_args(argc, argv);
    if (a.command == "validate") return cmd_validate(a);
    if (a.command == "sweep") return cmd_sweep(a);
    if (a.command == "compare-x") return cmd_compare_x(a);
    if (a.command == "wall") return cmd_wall(a);
    if (a.command == "reconstruct") return cmd_reconstruct(a);
    if (a.command == "identify") return cmd_identify(a);
    std::fprintf(
        stderr,
        "usage: polibot-suspension-model validate [--json FILE] | sweep --out DIR [--check] |"
        " compare-x --out DIR [--check] | wall --out DIR [--check] | reconstruct |"
        " identify [--samples N] [--seed S] [--trends] [--json FILE] [--write-geometries DIR]\n"
        "  common: --geometry FILE (default %s) --reference FILE\n",
        default_geometry_path().c_str());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "polibot-suspension-model: %s\n", e.what());
    return 2;
  }
}
