#include "polibot/sim/validation.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "polibot/sim/simulation.hpp"

namespace polibot::sim {
namespace {

struct Trace {
  std::vector<double> t, x, vz, vx, wy;  // 100 Hz
  double sim_s = 0.0, wall_s = 0.0;
  // static configuration at the end of the run (left side)
  double static_vals[7] = {};
  double feature_x = 0.0;
  double feature_len = 0.0;
  std::string terrain_type;
};

Trace run(const std::string& file, const SimParams& params, bool locked, double max_duration_s) {
  Scenario sc = load_scenario(file);
  sc.locked = locked;
  if (max_duration_s > 0) sc.duration_s = std::min(sc.duration_s, max_duration_s);
  Simulation sim(sc, params);
  Trace tr;
  tr.feature_x = sim.terrain().feature_x_m();
  tr.feature_len = sim.terrain().feature_length_m();
  tr.terrain_type = sim.terrain().type();
  const auto w0 = std::chrono::steady_clock::now();
  const int64_t decim = 10000 / sim.step_us();
  int64_t k = 0;
  while (!sim.done()) {
    sim.step(nullptr, nullptr);
    if (++k % std::max<int64_t>(1, decim) == 0) {
      const RideSample& r = sim.ride();
      tr.t.push_back(r.t_s);
      tr.x.push_back(r.x_a_m);
      tr.vz.push_back(r.cog_vz_m_s);
      tr.vx.push_back(r.cog_vx_m_s);
      tr.wy.push_back(r.pitch_rate_rad_s);
    }
  }
  tr.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
  tr.sim_s = sc.duration_s;
  // Static configuration (Table 4.7 variables) from the final state, thesis conventions.
  const Vehicle& v = sim.vehicle();
  double a[3], rpy[3];
  v.hull_position(a);
  v.hull_rpy(rpy);
  const VehicleGeometry& g = v.geometry();
  // W3 centre forward of A in the ground frame: hull (x, z) rotated by the pitch.
  const double th = rpy[1];
  const double x3 = g.wheel[2].x * std::cos(th) + g.wheel[2].z * std::sin(th);
  tr.static_vals[0] = x3 * 1000.0;  // X_A: A is x3 behind the W3 contact point
  tr.static_vals[1] = (a[2] - v.terrain().base_height(a[0], a[1])) * 1000.0;
  tr.static_vals[2] = th * 180.0 / M_PI;
  for (int i = 0; i < 4; ++i) tr.static_vals[3 + i] = v.side(0).joint_rad[i] * 180.0 / M_PI;
  return tr;
}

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

// Signals inside the window: from the first sample at 95 % of the commanded speed (the thesis
// runs start at speed) while x_A <= x1 (the run ends once the rear has left the obstacle).
// Velocity and its 100 Hz difference (what a 100 Hz IMU sees).
void window(const Trace& tr, double v_cmd, double x0, double x1, std::vector<double>* vz,
            std::vector<double>* az, std::vector<double>* ax, std::vector<double>* wy,
            std::vector<double>* ay) {
  bool started = false;
  for (size_t i = 1; i < tr.t.size(); ++i) {
    if (!started && tr.vx[i] >= 0.95 * v_cmd) started = true;
    if (!started || tr.x[i] < x0 || tr.x[i] > x1) continue;
    const double dt = tr.t[i] - tr.t[i - 1];
    vz->push_back(tr.vz[i]);
    az->push_back((tr.vz[i] - tr.vz[i - 1]) / dt);
    ax->push_back((tr.vx[i] - tr.vx[i - 1]) / dt);
    wy->push_back(tr.wy[i] * 180.0 / M_PI);
    ay->push_back((tr.wy[i] - tr.wy[i - 1]) / dt * 180.0 / M_PI);
  }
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

}  // namespace

std::string run_validation(const ValidationOptions& o) {
  const SimParams params = load_sim_params(o.params_path);
  const YAML::Node thesis = YAML::LoadFile(o.reference_json);  // JSON is YAML
  struct Row {
    std::string scenario, metric;
    double unlocked, locked, th_unlocked, th_locked;
  };
  std::vector<Row> rows;
  double sim_total = 0.0, wall_total = 0.0;
  auto path = [&](const char* f) { return o.scenario_dir + "/" + f; };
  // Front and rear ends of the vehicle relative to A (idler front, W6 rear), for the windows.
  const double rear = 0.38, front = 0.48;

  // ---- static (Table 4.7): unlocked and locked give the same rest pose ----
  {
    Trace u = run(path("static.yaml"), params, false, -1);
    sim_total += u.sim_s;
    wall_total += u.wall_s;
    const char* names[7] = {"X_A_mm",     "Z_A_mm",     "theta_deg", "theta1_deg",
                            "theta2_deg", "theta3_deg", "theta4_deg"};
    const YAML::Node real = thesis["table_4_7_static"]["real_robot"];
    for (int i = 0; i < 7; ++i)
      rows.push_back({"static", names[i], u.static_vals[i], u.static_vals[i],
                      real && real.IsSequence() ? real[i].as<double>() : NAN, NAN});
  }
  // ---- dynamic cases ----
  struct Case {
    const char* name;
    const char* file;
    double len;  // feature length along x after feature_x, m (1e9: whole run, < 0: terrain's)
    double v;    // commanded speed, m/s
  };
  const Case cases[] = {{"bump", "bump.yaml", 0.07, 0.55},
                        {"ditch", "ditch.yaml", -1.0, 0.1},
                        {"step", "step.yaml", 0.0, 0.5},
                        {"iso_f", "iso_f.yaml", 1e9, 0.5},
                        {"strips_0.1", "strips_0.1.yaml", 1e9, 0.1},
                        {"strips_0.2", "strips_0.2.yaml", 1e9, 0.2}};
  for (const Case& c : cases) {
    const double cap = o.reduced && std::string(c.name) == "iso_f" ? 12.0 : -1.0;
    Trace tr[2] = {run(path(c.file), params, false, cap), run(path(c.file), params, true, cap)};
    const bool n_is_strips = std::string(c.name).rfind("strips", 0) == 0;
    Stat vz[2], az[2], ax[2], wy[2], ay[2];
    for (int l = 0; l < 2; ++l) {
      sim_total += tr[l].sim_s;
      wall_total += tr[l].wall_s;
      // len < 0: the obstacle's own length as the terrain built it (the ditch, from its scenario).
      const double len = c.len < 0 ? tr[l].feature_len : c.len;
      double x0 = -1e9, x1 = len > 1e8 ? 1e9 : tr[l].feature_x + len + rear + 0.5;
      if (n_is_strips) {
        // Riding on the strips: from the rear wheel past the first strip to the front at the last.
        x0 = tr[l].feature_x + rear + 0.1;
        x1 = tr[l].feature_x + tr[l].feature_len - front;
      }
      std::vector<double> a, b, d, e, f;
      window(tr[l], c.v, x0, x1, &a, &b, &d, &e, &f);
      vz[l] = stats(a);
      az[l] = stats(b);
      ax[l] = stats(d);
      wy[l] = stats(e);
      ay[l] = stats(f);
    }
    const std::string n = c.name;
    auto add = [&](const std::string& metric, double u, double l, double tu, double tl) {
      rows.push_back({n, metric, u, l, tu, tl});
    };
    if (n == "bump") {
      const char* m[4] = {"BV_m_s", "BA_m_s2", "AV_deg_s", "AA_deg_s2"};
      Stat* s[4] = {vz, az, wy, ay};
      for (int i = 0; i < 4; ++i) {
        add(std::string(m[i]) + "_rms", s[i][0].rms, s[i][1].rms,
            ref(thesis, {"table_4_14_bump_0p55", "rms", "unlocked", m[i]}),
            ref(thesis, {"table_4_14_bump_0p55", "rms", "locked", m[i]}));
        add(std::string(m[i]) + "_p2p", s[i][0].p2p, s[i][1].p2p,
            ref(thesis, {"table_4_14_bump_0p55", "peak_to_peak", "unlocked", m[i]}),
            ref(thesis, {"table_4_14_bump_0p55", "peak_to_peak", "locked", m[i]}));
      }
    } else if (n == "ditch") {
      add("VA_rms", az[0].rms, az[1].rms,
          ref(thesis, {"table_4_15_ditch_0p1", "rms", "unlocked", "VA"}),
          ref(thesis, {"table_4_15_ditch_0p1", "rms", "locked", "VA"}));
      add("VA_p2p", az[0].p2p, az[1].p2p,
          ref(thesis, {"table_4_15_ditch_0p1", "peak_to_peak", "unlocked", "VA"}),
          ref(thesis, {"table_4_15_ditch_0p1", "peak_to_peak", "locked", "VA"}));
      add("LA_rms", ax[0].rms, ax[1].rms,
          ref(thesis, {"table_4_15_ditch_0p1", "rms", "unlocked", "LA"}),
          ref(thesis, {"table_4_15_ditch_0p1", "rms", "locked", "LA"}));
      add("LA_p2p", ax[0].p2p, ax[1].p2p,
          ref(thesis, {"table_4_15_ditch_0p1", "peak_to_peak", "unlocked", "LA"}),
          ref(thesis, {"table_4_15_ditch_0p1", "peak_to_peak", "locked", "LA"}));
    } else if (n == "step" || n == "iso_f") {
      const std::string t = n == "step" ? "table_4_16_step_0p5" : "table_4_17_iso_f_0p5";
      add("VA_rms", az[0].rms, az[1].rms, ref(thesis, {t, "rms", "unlocked", "VA"}),
          ref(thesis, {t, "rms", "locked", "VA"}));
      add("VA_p2p", az[0].p2p, az[1].p2p, ref(thesis, {t, "peak_to_peak", "unlocked", "VA"}),
          ref(thesis, {t, "peak_to_peak", "locked", "VA"}));
    } else {
      const std::string sp = n == "strips_0.1" ? "0.1" : "0.2";
      // The thesis gives one simulated value (suspension working) and the measured one.
      add("VA_rms", az[0].rms, az[1].rms,
          ref(thesis, {"strips_section_4_2_4_2", "vertical_acc_rms_m_s2", sp, "simulated"}), NAN);
    }
  }
  const double rtf = wall_total > 0 ? sim_total / wall_total : 0.0;

  // ---- JSON ----
  std::map<std::string, std::vector<const Row*>> by;
  std::vector<std::string> order;
  for (const Row& r : rows) {
    if (!by.count(r.scenario)) order.push_back(r.scenario);
    by[r.scenario].push_back(&r);
  }
  std::ostringstream js;
  js << "{\n  \"realtime_factor\": " << num(rtf)
     << ",\n  \"reduced\": " << (o.reduced ? "true" : "false") << ",\n  \"scenarios\": {\n";
  for (size_t i = 0; i < order.size(); ++i) {
    js << "    \"" << order[i] << "\": {\n";
    const auto& rs = by[order[i]];
    for (size_t j = 0; j < rs.size(); ++j) {
      const Row& r = *rs[j];
      js << "      \"" << r.metric << "_unlocked\": " << num(r.unlocked) << ",\n"
         << "      \"" << r.metric << "_locked\": " << num(r.locked) << ",\n"
         << "      \"" << r.metric << "_thesis_unlocked\": " << num(r.th_unlocked) << ",\n"
         << "      \"" << r.metric << "_thesis_locked\": " << num(r.th_locked)
         << (j + 1 < rs.size() ? ",\n" : "\n");
    }
    js << "    }" << (i + 1 < order.size() ? ",\n" : "\n");
  }
  js << "  }\n}\n";

  if (o.verbose) {
    std::printf("%-11s %-14s %11s %11s %11s %11s  %s\n", "scenario", "metric", "unlocked",
                "thesis_u", "locked", "thesis_l", "within +-35%");
    for (const Row& r : rows) {
      auto ok = [](double v, double t) {
        if (!std::isfinite(t) || !std::isfinite(v)) return std::string("-");
        return std::abs(v - t) <= 0.35 * std::abs(t) ? std::string("yes") : std::string("NO");
      };
      std::printf("%-11s %-14s %11.4g %11.4g %11.4g %11.4g  %s/%s\n", r.scenario.c_str(),
                  r.metric.c_str(), r.unlocked, r.th_unlocked, r.locked, r.th_locked,
                  ok(r.unlocked, r.th_unlocked).c_str(), ok(r.locked, r.th_locked).c_str());
    }
    std::printf("lockstep real-time factor over the validation runs: %.1f\n", rtf);
  }
  return js.str();
}

}  // namespace polibot::sim
