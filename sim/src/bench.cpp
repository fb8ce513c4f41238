// polibot-bench-sim (make bench, issue 15):
//  1. the bare-Bullet anchor: a plain Bullet model of the same bodies (hull + 12 wheels on hinges,
//     wheels colliding with a heightfield of the flat paved terrain, default solver, 1 kHz), and
//     the whole simulator (vehicle + terrain contact + firmware in the loop + sensors + CAN frames
//     into a candump writer) on the same terrain, timed in the same run; the goal is stated as a
//     ratio of the two realtime factors (>= 3), since absolute speed is not a stable figure on a
//     shared machine;
//  2. the fidelity/speed trade-off: the reduced validation (every RMS figure of Tables 4.14-4.17)
//     for physics steps 0.25 .. 2 ms with the explicit and the implicit arm coupling;
//  3. contact-sampling trade-off on the bump (bounce-acceleration RMS vs RTF);
//  4. the 2 Hz terrain patch on the Mars map: the heaviest step with the patch built in one step
//     (lockstep) and spread over steps (realtime's --patch-rows-per-step 4), as ratios to the
//     median step of the same run.
//
//   polibot-bench-sim [--json FILE] [--seconds S] [--quick] [--params FILE]
// (make bench runs it pinned to one core with --json; the full validation report is run by
// tools/run_benchmarks.sh as `polibot-sim validate`.)
#include <BulletCollision/CollisionShapes/btHeightfieldTerrainShape.h>
#include <btBulletDynamicsCommon.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "polibot/can_bus/can_transport.hpp"
#include "polibot/core/resources.hpp"
#include "polibot/sim/simulation.hpp"
#include "polibot/sim/validation.hpp"

namespace {
struct LogSink final : polibot::core::CanSink {
  polibot::can_bus::CandumpLogWriter* log;
  bool send(const polibot::can::CanFrame& f) override { return log->write(f); }
};

struct Result {
  double rtf, ba_rms, rtf_cpu;  // wall-clock RTF, bounce-acc RMS, RTF on process CPU time
};

double cpu_now() { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; }

Result run(const std::string& scenario, polibot::sim::SimParams params, double dt,
           int wheel_samples, int span_samples, double seconds) {
  polibot::sim::Scenario sc = polibot::sim::load_scenario(scenario);
  sc.physics_dt_s = dt;
  if (seconds > 0) sc.duration_s = seconds;
  params.vehicle.wheel_samples = wheel_samples;
  params.vehicle.span_samples = span_samples;
  polibot::sim::Simulation sim(sc, params);
  polibot::can_bus::CandumpLogWriter log("/dev/null", "vcan0");
  LogSink sink;
  sink.log = &log;
  std::vector<double> vz;
  const auto t0 = std::chrono::steady_clock::now();
  const double c0 = cpu_now();
  int64_t k = 0;
  const int64_t decim = std::max<int64_t>(1, 10000 / sim.step_us());
  while (!sim.done()) {
    sim.step(&sink, nullptr);
    if (++k % decim == 0) vz.push_back(sim.ride().cog_vz_m_s);
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double cpu = cpu_now() - c0;
  double s2 = 0;
  int n = 0;
  for (size_t i = 1; i < vz.size(); ++i) {
    const double a = (vz[i] - vz[i - 1]) / 0.01;
    s2 += a * a;
    ++n;
  }
  return {sc.duration_s / wall, n ? std::sqrt(s2 / n) : 0.0, cpu > 0 ? sc.duration_s / cpu : 0.0};
}

// The bare-Bullet anchor: hull box + 6 wheels per side (cylinders at W1..W6 of the geometry
// file) on btHingeConstraint with velocity motors, colliding with a btHeightfieldTerrainShape of
// the scenario's terrain (2 cm cells), Bullet's default collision configuration, broadphase and
// sequential-impulse solver (10 iterations), fixed 1 ms step. Returns the RTF (wall, CPU).
Result bare_bullet(const polibot::sim::Terrain& terrain, const polibot::sim::VehicleGeometry& g,
                   double x0, double v, double seconds, double res) {
  const double len = 12.0, width = 2.0;
  const int nx = static_cast<int>(len / res) + 1, ny = static_cast<int>(width / res) + 1;
  std::vector<double> hf(static_cast<size_t>(nx) * ny);
  double hmin = 1e30, hmax = -1e30;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const double h = terrain.height(x0 - 1.0 + i * res, -0.5 * width + j * res);
      hf[static_cast<size_t>(j) * nx + i] = h;
      hmin = std::min(hmin, h);
      hmax = std::max(hmax, h);
    }
  auto config = std::make_unique<btDefaultCollisionConfiguration>();
  auto dispatcher = std::make_unique<btCollisionDispatcher>(config.get());
  auto broadphase = std::make_unique<btDbvtBroadphase>();
  auto solver = std::make_unique<btSequentialImpulseConstraintSolver>();
  auto world = std::make_unique<btDiscreteDynamicsWorld>(dispatcher.get(), broadphase.get(),
                                                         solver.get(), config.get());
  world->setGravity(btVector3(0, 0, -9.81));
  auto ground_shape = std::make_unique<btHeightfieldTerrainShape>(
      nx, ny, hf.data(), 1.0, hmin - 0.01, hmax + 0.01, 2, PHY_DOUBLE, false);
  ground_shape->setLocalScaling(btVector3(res, res, 1.0));
  btTransform gt;
  gt.setIdentity();
  gt.setOrigin(btVector3(x0 - 1.0 + 0.5 * len, 0.0, 0.5 * (hmin + hmax)));
  btRigidBody ground(btRigidBody::btRigidBodyConstructionInfo(0.0, nullptr, ground_shape.get()));
  ground.setWorldTransform(gt);
  ground.setFriction(0.9);
  world->addRigidBody(&ground);

  const double z_a = terrain.height(x0, 0.0) + g.calibration_z_a_m;
  btBoxShape hull_shape(btVector3(0.45, 0.25, 0.1));
  btVector3 hull_inertia;
  hull_shape.calculateLocalInertia(85.0, hull_inertia);
  btTransform ht;
  ht.setIdentity();
  ht.setOrigin(btVector3(x0, 0.0, z_a));
  btRigidBody::btRigidBodyConstructionInfo hinfo(85.0, nullptr, &hull_shape, hull_inertia);
  hinfo.m_startWorldTransform = ht;
  btRigidBody hull(hinfo);
  hull.setActivationState(DISABLE_DEACTIVATION);
  world->addRigidBody(&hull);
  std::vector<std::unique_ptr<btCylinderShape>> shapes;
  std::vector<std::unique_ptr<btRigidBody>> wheels;
  std::vector<std::unique_ptr<btHingeConstraint>> hinges;
  for (int s = 0; s < 2; ++s)
    for (int w = 0; w < 6; ++w) {
      const double r = g.radius_m[w];
      shapes.push_back(std::make_unique<btCylinderShape>(btVector3(r, 0.05, r)));  // axis y
      btVector3 inertia;
      shapes.back()->calculateLocalInertia(1.0, inertia);
      const btVector3 local(g.wheel[w].x, (s == 0 ? 0.5 : -0.5) * g.track_gauge_m, g.wheel[w].z);
      btTransform wt;
      wt.setIdentity();
      wt.setOrigin(ht * local);
      btRigidBody::btRigidBodyConstructionInfo winfo(1.0, nullptr, shapes.back().get(), inertia);
      winfo.m_startWorldTransform = wt;
      wheels.push_back(std::make_unique<btRigidBody>(winfo));
      wheels.back()->setFriction(0.9);
      wheels.back()->setActivationState(DISABLE_DEACTIVATION);
      world->addRigidBody(wheels.back().get());
      const btVector3 axis(0, 1, 0);
      hinges.push_back(std::make_unique<btHingeConstraint>(hull, *wheels.back(), local,
                                                           btVector3(0, 0, 0), axis, axis));
      hinges.back()->enableAngularMotor(true, v / r, 5.0);
      world->addConstraint(hinges.back().get(), true);
    }
  const int steps = static_cast<int>(std::lround(seconds / 0.001));
  const auto t0 = std::chrono::steady_clock::now();
  const double c0 = cpu_now();
  for (int i = 0; i < steps; ++i) world->stepSimulation(0.001, 0, 0.001);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double cpu = cpu_now() - c0;
  const double moved = hull.getCenterOfMassPosition().x() - x0;
  for (auto& h : hinges) world->removeConstraint(h.get());
  for (auto& w : wheels) world->removeRigidBody(w.get());
  world->removeRigidBody(&hull);
  world->removeRigidBody(&ground);
  std::printf(
      "bare Bullet, %.0f mm heightfield cells: %d steps in %.2f s CPU, hull moved %.2f m "
      "(commanded %.2f m)\n",
      res * 1e3, steps, cpu, moved, v * seconds);
  return {seconds / wall, 0.0, cpu > 0 ? seconds / cpu : 0.0};
}

// Reduced validation for each (step, arm coupling) variant: RTF and every RMS figure.
std::string tradeoff_table(bool quick, const std::string& params_path) {
  polibot::sim::ValidationOptions o;
  o.scenario_dir = polibot::core::find_share("scenarios");
  o.params_path = params_path;
  o.reference_json = polibot::core::find_share("data/thesis-reference.json");
  o.reduced = true;
  o.verbose = false;
  o.sensitivity = false;
  struct Variant {
    double dt_ms;
    int implicit;
  };
  std::vector<Variant> vs = {{0.25, 0}, {0.5, 0}, {1.0, 0}, {0.5, 1}, {1.0, 1}, {2.0, 1}};
  if (quick) vs = {{1.0, 0}, {1.0, 1}};
  std::printf("# trade-off: reduced validation per variant (RMS, unlocked/locked; thesis last)\n");
  std::string js;
  bool header = false;
  std::vector<polibot::sim::ValidationRow> thesis_rows;
  for (const Variant& v : vs) {
    o.physics_dt_s = v.dt_ms * 1e-3;
    o.implicit_arms = v.implicit;
    const polibot::sim::ValidationReport rep = polibot::sim::validate_against_thesis(o);
    std::vector<const polibot::sim::ValidationRow*> rms;
    for (const auto& r : rep.rows)
      if (r.metric.size() > 4 && r.metric.compare(r.metric.size() - 4, 4, "_rms") == 0)
        rms.push_back(&r);
    if (!header) {
      std::printf("%6s %4s %-8s %6s", "dt_ms", "sub", "arms", "RTFcpu");
      for (const auto* r : rms)
        std::printf(" %17s", (r->scenario + ":" + r->metric).substr(0, 17).c_str());
      std::printf("\n");
      header = true;
    }
    std::printf("%6.2f %4d %-8s %6.1f", v.dt_ms, static_cast<int>(std::lround(1.0 / v.dt_ms)),
                v.implicit ? "implicit" : "explicit", rep.cpu_realtime_factor);
    for (const auto* r : rms) std::printf(" %8.4g/%-8.4g", r->unlocked, r->locked);
    std::printf("\n");
    char b[160];
    std::snprintf(b, sizeof b,
                  "%s    {\"dt_ms\": %.2f, \"substeps_per_ms\": %.2f, \"implicit_arms\": %s, "
                  "\"rtf_cpu\": %.2f, \"rtf\": %.2f, \"rms\": {",
                  js.empty() ? "" : ",\n", v.dt_ms, 1.0 / v.dt_ms, v.implicit ? "true" : "false",
                  rep.cpu_realtime_factor, rep.realtime_factor);
    js += b;
    for (size_t i = 0; i < rms.size(); ++i) {
      std::snprintf(b, sizeof b, "%s\"%s:%s\": [%.5g, %.5g]", i ? ", " : "",
                    rms[i]->scenario.c_str(), rms[i]->metric.c_str(), rms[i]->unlocked,
                    rms[i]->locked);
      js += b;
    }
    js += "}}";
    if (thesis_rows.empty())
      for (const auto* r : rms) thesis_rows.push_back(*r);
  }
  std::printf("%6s %4s %-8s %6s", "thesis", "", "", "");
  for (const auto& r : thesis_rows) std::printf(" %8.4g/%-8.4g", r.th_unlocked, r.th_locked);
  std::printf("\n");
  return js;
}
}  // namespace

struct NullMessages final : polibot::core::MessageSink {
  void publish_raw(const char*, const uint8_t*, int, int64_t) override {}
};

struct StepTimes {
  double median_us, p999_us, max_us;
};

// Step wall times of `seconds` on the Mars map (rover at rest; every patch sampled, encoded and
// "sent" to a sink that drops it), the patch built in one step (rows 0) or spread.
StepTimes patch_step_times(const std::string& scenario, const polibot::sim::SimParams& params,
                           int rows_per_step, double seconds) {
  polibot::sim::Scenario sc = polibot::sim::load_scenario(scenario);
  sc.duration_s = seconds;
  polibot::sim::Simulation sim(sc, params);
  sim.set_patch_rows_per_step(rows_per_step);
  polibot::can_bus::CandumpLogWriter log("/dev/null", "vcan0");
  LogSink sink;
  sink.log = &log;
  NullMessages lcm;
  std::vector<double> us;
  us.reserve(static_cast<size_t>(seconds * 1e6 / sim.step_us()) + 1);
  while (!sim.done()) {
    const auto t0 = std::chrono::steady_clock::now();
    sim.step(&sink, &lcm);
    us.push_back(
        std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
  }
  std::sort(us.begin(), us.end());
  auto at = [&](double q) { return us[static_cast<size_t>(q * (us.size() - 1))]; };
  return {at(0.5), at(0.999), us.back()};
}

// 1. The whole simulator against the bare-Bullet anchor (issue 15's speed goal), at 1 ms and at
// the ride scenarios' step; printed here, written to the JSON by main.
struct Anchor {
  Result ref{}, bare{}, bare_coarse{}, ride{};
  double ratio = 0.0, ride_dt = 0.0, ratio_ride = 0.0;
};
Anchor anchor_comparison(const std::string& dir, const polibot::sim::SimParams& params,
                         double seconds) {
  Anchor a;
  std::printf("# lockstep, all sensors + firmware + CAN frames -> candump writer, one core\n");
  const int wn = params.vehicle.wheel_samples, sn = params.vehicle.span_samples;
  a.ref = run(dir + "flat.yaml", params, 0.001, wn, sn, seconds);
  // The anchor on the same terrain (the flat scenario's paved ground, with its roughness).
  // The anchor's heightfield: 20 mm cells (the scale of the thesis obstacles: a 70 mm bump, a
  // 60 mm strip); 50 mm cells shown too, since the anchor's cost depends on it.
  {
    polibot::sim::Scenario sc = polibot::sim::load_scenario(dir + "flat.yaml");
    sc.duration_s = 0.01;
    polibot::sim::Simulation sim(sc, params);
    const auto& g = sim.vehicle().geometry();
    a.bare = bare_bullet(sim.terrain(), g, sc.start.x, 0.1, seconds, 0.02);
    a.bare_coarse = bare_bullet(sim.terrain(), g, sc.start.x, 0.1, seconds, 0.05);
  }
  auto ratio_to = [](const Result& r, const Result& b) {
    return b.rtf_cpu > 0 ? r.rtf_cpu / b.rtf_cpu : 0.0;
  };
  a.ratio = ratio_to(a.ref, a.bare);
  // The same flat run at the step the thesis-comparison scenarios declare (bump.yaml's
  // physics_dt_s, 0.25 ms: where their figures converge), against the same 1 kHz anchor.
  a.ride_dt = polibot::sim::load_scenario(dir + "bump.yaml").physics_dt_s;
  a.ride = run(dir + "flat.yaml", params, a.ride_dt, wn, sn, seconds);
  a.ratio_ride = ratio_to(a.ride, a.bare);
  std::printf(
      "flat 0.1 m/s, dt 1 ms: simulator RTF %.1f wall, %.1f CPU; bare Bullet (hull + 12 hinged "
      "wheels, heightfield, default solver, 1 kHz) RTF %.1f wall, %.1f CPU\n"
      "ratio simulator / bare Bullet (CPU time) = %.2f  (issue 15 goal: >= 3); with 50 mm "
      "cells: bare RTF %.1f CPU, ratio %.2f\n",
      a.ref.rtf, a.ref.rtf_cpu, a.bare.rtf, a.bare.rtf_cpu, a.ratio, a.bare_coarse.rtf_cpu,
      ratio_to(a.ref, a.bare_coarse));
  std::printf(
      "at the ride scenarios' step (%.2f ms, bump.yaml): simulator RTF %.1f CPU, ratio to the "
      "same bare Bullet %.2f (50 mm cells: %.2f)\n",
      a.ride_dt * 1e3, a.ride.rtf_cpu, a.ratio_ride, ratio_to(a.ride, a.bare_coarse));
  return a;
}

int main(int argc, char** argv) {
  double seconds = 20.0;
  bool quick = false;
  std::string json;
  // --params: a variant's parameter file (e.g. an overlay `base: polibot_sim.yaml`) for the
  // simulator runs and the trade-off table; the bare-Bullet anchor does not depend on it.
  std::string params_path = polibot::sim::default_params_path();
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--help") || !std::strcmp(argv[i], "-h")) {
      std::printf(
          "usage: polibot-bench-sim [--json FILE] [--seconds S] [--quick] [--params FILE]\n");
      return 0;
    }
    if (!std::strcmp(argv[i], "--json") && i + 1 < argc)
      json = argv[++i];
    else if (!std::strcmp(argv[i], "--seconds") && i + 1 < argc)
      seconds = std::atof(argv[++i]);
    else if (!std::strcmp(argv[i], "--quick"))
      quick = true;
    else if (!std::strcmp(argv[i], "--params") && i + 1 < argc)
      params_path = argv[++i];
    else {
      std::fprintf(stderr, "polibot-bench-sim: unknown argument '%s' (--help)\n", argv[i]);
      return 2;
    }
  }
  const std::string dir = polibot::core::find_share("scenarios") + "/";
  const polibot::sim::SimParams params = polibot::sim::load_sim_params(params_path);
  const Anchor an = anchor_comparison(dir, params, seconds);
  const std::string tradeoff = tradeoff_table(quick, params_path);

  std::printf("# contact sampling on the bump at 0.55 m/s (BA rms at 100 Hz, m/s^2), dt 1 ms\n");
  std::printf("%8s %8s %8s %10s\n", "wheel_n", "span_n", "RTFcpu", "BA_rms");
  std::string rows;
  const int samples[][2] = {{12, 6}, {24, 10}, {48, 20}};
  for (const auto& s : samples) {
    if (quick && s[0] != 24) continue;
    const Result r = run(dir + "bump.yaml", params, 0.001, s[0], s[1], -1);
    std::printf("%8d %8d %8.1f %10.4f\n", s[0], s[1], r.rtf_cpu, r.ba_rms);
    char b[200];
    std::snprintf(b, sizeof b,
                  "%s    {\"dt_ms\": 1.0, \"wheel_samples\": %d, \"span_samples\": %d, \"rtf\": "
                  "%.2f, \"rtf_cpu\": %.2f, \"bump_ba_rms\": %.4f}",
                  rows.empty() ? "" : ",\n", s[0], s[1], r.rtf, r.rtf_cpu, r.ba_rms);
    rows += b;
  }
  // 4. The terrain patch: one step vs spread (what realtime does, sim/README.md "Speed").
  std::printf("# terrain patch on the Mars map (2 Hz, 160 x 160 cells), rover at rest, dt 1 ms\n");
  const double patch_s = quick ? 5.0 : 20.0;
  const StepTimes one = patch_step_times(dir + "mars_default.yaml", params, 0, patch_s);
  const StepTimes spread = patch_step_times(dir + "mars_default.yaml", params, 4, patch_s);
  std::printf(
      "patch in one step: median step %.1f us, p99.9 %.1f us, heaviest %.1f us (%.1fx the "
      "median)\nspread, 4 rows a step: median step %.1f us, p99.9 %.1f us, heaviest %.1f us "
      "(%.1fx the median)\n",
      one.median_us, one.p999_us, one.max_us, one.max_us / one.median_us, spread.median_us,
      spread.p999_us, spread.max_us, spread.max_us / spread.median_us);
  if (!json.empty()) {
    std::ofstream f(json);
    f << "{\n  \"realtime_factor\": " << an.ref.rtf
      << ",\n  \"realtime_factor_cpu_time\": " << an.ref.rtf_cpu
      << ",\n  \"bare_bullet_realtime_factor\": " << an.bare.rtf
      << ",\n  \"bare_bullet_realtime_factor_cpu_time\": " << an.bare.rtf_cpu
      << ",\n  \"ratio_to_bare_bullet_cpu_time\": " << an.ratio
      << ",\n  \"bare_bullet_50mm_cells_realtime_factor_cpu_time\": " << an.bare_coarse.rtf_cpu
      << ",\n  \"ratio_to_bare_bullet_goal\": 3"
      << ",\n  \"ride_step_s\": " << an.ride_dt
      << ",\n  \"realtime_factor_cpu_time_at_ride_step\": " << an.ride.rtf_cpu
      << ",\n  \"ratio_to_bare_bullet_cpu_time_at_ride_step\": " << an.ratio_ride
      << ",\n  \"scenario\": \"flat 0.1 m/s lockstep, all sensors + firmware + CAN -> candump\",\n"
      << "  \"tradeoff_validation\": [\n"
      << tradeoff << "\n  ],\n  \"tradeoff_sampling_bump\": [\n"
      << rows << "\n  ],\n  \"patch_steps_mars\": {\"one_step\": {\"median_us\": " << one.median_us
      << ", \"p999_us\": " << one.p999_us << ", \"max_us\": " << one.max_us
      << "}, \"spread_4_rows\": {\"median_us\": " << spread.median_us
      << ", \"p999_us\": " << spread.p999_us << ", \"max_us\": " << spread.max_us << "}}\n}\n";
  }
  return 0;
}
