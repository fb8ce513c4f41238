// polibot-bench-suspension: speed goals of issue 5.
//   warm-started solve of one side (goal <= 200 us), sinkage of 12 paths x 1000 points (<= 20 ms).
// Timing with std::chrono is fine here: this is a benchmark executable, not algorithm code.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <vector>

#include "polibot/core/resources.hpp"
#include "polibot/suspension/model.hpp"
#include "polibot/suspension/sinkage.hpp"
#include "polibot/suspension/suspension_node.hpp"

using namespace polibot::suspension;
using Clock = std::chrono::steady_clock;

int main(int argc, char** argv) {
  if (argc > 1) {
    const bool help = std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0;
    std::fprintf(help ? stdout : stderr, "usage: polibot-bench-suspension  (no arguments)\n");
    return help ? 0 : 2;
  }
  const PolibotGeometry g = load_geometry(default_geometry_path());
  SuspensionModel model(g);
  FlatTerrain flat;
  ModelInputs in;
  in.terrain = &flat;
  const SuspensionSolution base = model.solve(in);
  if (!base.ok()) return 1;
  // Warm start: the terrain changes a little between 20 Hz steps (a bump creeping under W3).
  std::vector<double> us;
  ModelVector x = SuspensionModel::pack(base);
  int failures = 0, iterations = 0;
  const int n = 2000;
  for (int k = 0; k < n; ++k) {
    // A perceived profile (continuous, 2 cm samples) sliding under the track at 0.2 m/s.
    double hs[66];
    for (int i = 0; i < 66; ++i) {
      const double xm = -0.3 + 0.02 * i + 0.01 * k;
      hs[i] = 0.03 * std::sin(2.0 * xm) + 0.01 * std::sin(7.0 * xm);
    }
    const double h0 = hs[15];  // f_te(0) = 0 at W3's contact (i = 15)
    for (int i = 0; i < 66; ++i) hs[i] -= h0;
    SampledTerrain profile;
    profile.set(-0.3, 0.02, hs, 66);
    ModelInputs ik = in;
    ik.terrain = &profile;
    const auto t0 = Clock::now();
    const SuspensionSolution s = model.solve_warm(ik, x);
    const auto t1 = Clock::now();
    us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    if (s.ok()) {
      x = SuspensionModel::pack(s);
      iterations += s.iterations;
    } else {
      ++failures;
      if (failures <= 5)
        std::printf("  failure at step %d: status %d residual %.3g after %d iterations\n", k,
                    static_cast<int>(s.status), s.residual_norm, s.iterations);
    }
  }
  std::sort(us.begin(), us.end());
  const double median = us[us.size() / 2], p99 = us[us.size() * 99 / 100];
  std::printf(
      "warm-started solve: median %.1f us, p99 %.1f us, %.2f iterations/solve, %d failures "
      "(goal <= 200 us)\n",
      median, p99, static_cast<double>(iterations) / (n - failures), failures);
  const auto tb0 = Clock::now();
  const SinkageService sink(g);
  const auto tb1 = Clock::now();
  std::printf("sinkage table build: %.1f ms (init only)\n",
              std::chrono::duration<double, std::milli>(tb1 - tb0).count());
  polibot::core::ParamReader params =
      polibot::core::ParamReader::from_file(polibot::core::find_config("suspension.yaml"));
  const BekkerParams sand =
      read_suspension_params(params, polibot::core::load_world(polibot::core::default_world_path()))
          .sinkage_bekker;  // world.yaml soils.sand
  double best = 1e300, acc = 0.0;
  for (int rep = 0; rep < 20; ++rep) {
    const auto t0 = Clock::now();
    for (int path = 0; path < 12; ++path)
      for (int p = 0; p < 1000; ++p)
        acc +=
            sink.sinkage_m(0.3 * std::sin(0.01 * p + path), 0.2 * std::cos(0.013 * p - path), sand);
    const auto t1 = Clock::now();
    best = std::min(best, std::chrono::duration<double, std::milli>(t1 - t0).count());
  }
  std::printf("sinkage of 12 paths x 1000 points: %.3f ms (best of 20, goal <= 20 ms) [%g]\n", best,
              acc);
  const bool pass = median <= 200.0 && best <= 20.0 && failures == 0;
  std::printf("%s\n", pass ? "PASS" : "FAIL");
  return pass ? 0 : 1;
}
