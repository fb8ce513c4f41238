// polibot-bench-sim: lockstep real-time factor of the full simulator (vehicle + terrain contact +
// firmware in the loop + sensors + CAN frame output into a candump log), and the fidelity/speed
// trade-off of the step size and contact sampling: for each variant it prints the RTF and the
// bounce-acceleration RMS on the bump scenario (fidelity indicator vs the 1 ms / 24-sample
// reference). Also runs the full validation (polibot-sim validate equivalent) when asked.
//
//   polibot-bench-sim [--json FILE] [--seconds S] [--validate-json FILE]
// (make bench runs it pinned to one core with --json; the full validation report is run by
// tools/run_benchmarks.sh as `polibot-sim validate`.)
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <fstream>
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

Result run(const std::string& scenario, polibot::sim::SimParams params, double dt,
           int wheel_samples, int span_samples, double seconds, int iterations = -1) {
  if (iterations > 0) params.vehicle.solver_iterations = iterations;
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
  const std::clock_t c0 = std::clock();
  int64_t k = 0;
  const int64_t decim = 10000 / sim.step_us();
  while (!sim.done()) {
    sim.step(&sink, nullptr);
    if (++k % decim == 0) vz.push_back(sim.ride().cog_vz_m_s);
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double cpu = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
  double s2 = 0;
  int n = 0;
  for (size_t i = 1; i < vz.size(); ++i) {
    const double a = (vz[i] - vz[i - 1]) / 0.01;
    s2 += a * a;
    ++n;
  }
  return {sc.duration_s / wall, n ? std::sqrt(s2 / n) : 0.0, cpu > 0 ? sc.duration_s / cpu : 0.0};
}
}  // namespace

int main(int argc, char** argv) {
  double seconds = -1;
  std::string validate_json, json;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--help") || !std::strcmp(argv[i], "-h")) {
      std::printf("usage: polibot-bench-sim [--json FILE] [--seconds S] [--validate-json FILE]\n");
      return 0;
    }
    if (!std::strcmp(argv[i], "--json") && i + 1 < argc)
      json = argv[++i];
    else if (!std::strcmp(argv[i], "--seconds") && i + 1 < argc)
      seconds = std::atof(argv[++i]);
    else if (!std::strcmp(argv[i], "--validate-json") && i + 1 < argc)
      validate_json = argv[++i];
    else {
      std::fprintf(stderr, "polibot-bench-sim: unknown argument '%s' (--help)\n", argv[i]);
      return 2;
    }
  }
  const std::string dir = polibot::core::find_share("scenarios") + "/";
  const polibot::sim::SimParams params =
      polibot::sim::load_sim_params(polibot::sim::default_params_path());
  std::printf("# lockstep, all sensors + firmware + CAN frames -> candump writer, one core\n");
  const Result ref = run(dir + "flat.yaml", params, 0.001, params.vehicle.wheel_samples,
                         params.vehicle.span_samples, seconds);
  std::printf(
      "flat 0.1 m/s, dt 1 ms, %d/%d samples: RTF %.1f wall, %.1f on CPU time (goal >= 20)\n",
      params.vehicle.wheel_samples, params.vehicle.span_samples, ref.rtf, ref.rtf_cpu);
  std::printf("# fidelity/speed trade-off on the bump at 0.55 m/s (BA rms at 100 Hz, m/s^2)\n");
  std::printf("%8s %8s %8s %8s %10s\n", "dt_ms", "wheel_n", "span_n", "RTF", "BA_rms");
  const double dts[] = {0.0005, 0.001, 0.002};
  const int samples[][2] = {{12, 6}, {24, 10}, {48, 20}};
  std::string rows;
  for (double dt : dts)
    for (const auto& s : samples) {
      const Result r = run(dir + "bump.yaml", params, dt, s[0], s[1], -1);
      std::printf("%8.2f %8d %8d %8.1f %10.4f\n", dt * 1e3, s[0], s[1], r.rtf, r.ba_rms);
      char b[200];
      std::snprintf(b, sizeof b,
                    "%s    {\"dt_ms\": %.2f, \"wheel_samples\": %d, \"span_samples\": %d, \"rtf\": "
                    "%.2f, \"bump_ba_rms\": %.4f}",
                    rows.empty() ? "" : ",\n", dt * 1e3, s[0], s[1], r.rtf, r.ba_rms);
      rows += b;
    }
  // Constraint-solver iterations at the reference step and sampling.
  for (int it : {5, 10, 20, 40}) {
    const Result r = run(dir + "bump.yaml", params, 0.001, params.vehicle.wheel_samples,
                         params.vehicle.span_samples, -1, it);
    std::printf("solver iterations %2d: RTF %6.1f  BA_rms %.4f\n", it, r.rtf, r.ba_rms);
    char b[200];
    std::snprintf(
        b, sizeof b,
        ",\n    {\"dt_ms\": 1.0, \"solver_iterations\": %d, \"rtf\": %.2f, \"bump_ba_rms\": %.4f}",
        it, r.rtf, r.ba_rms);
    rows += b;
  }
  if (!json.empty()) {
    std::ofstream f(json);
    f << "{\n  \"realtime_factor\": " << ref.rtf
      << ",\n  \"realtime_factor_cpu_time\": " << ref.rtf_cpu
      << ",\n  \"realtime_factor_goal\": 20,\n  \"scenario\": \"flat 0.1 m/s lockstep, all sensors "
         "+ firmware + CAN -> candump\",\n"
      << "  \"tradeoff_bump\": [\n"
      << rows << "\n  ]\n}\n";
  }
  if (!validate_json.empty()) {
    polibot::sim::ValidationOptions o;
    o.scenario_dir = polibot::core::find_share("scenarios");
    o.params_path = polibot::sim::default_params_path();
    o.reference_json = polibot::core::find_share("data/thesis-reference.json");
    std::ofstream(validate_json) << polibot::sim::run_validation(o);
  }
  return 0;
}
