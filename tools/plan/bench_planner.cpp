// polibot-bench-planner: speed and quality goals of issue 6.
// All times are CPU time of the benchmark thread (CLOCK_THREAD_CPUTIME_ID).
//   1. global Laplace solve on a 680 x 680 grid (synthetic Mars terrain), one core, median of 5
//   2. fast solver vs plain Jacobi (Eq. 3.50) to the same relative residual on a grid Jacobi
//   finishes
//   3. local cycle (40 m window at 0.25 m, perceived patches) p50/p99/max and heap allocations
//   4. HAPF vs OMPL RRT*/PRM*/BIT* and the optimal 8-connected path on the shipped MovingAI maps
// Usage: polibot-bench-planner [--json FILE] [--budget S] [--quick] [--only
// global|jacobi|local|movingai]
#include <filesystem>
#include <time.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "plan_commands.hpp"
#include "polibot/core/alloc_counter.hpp"
#include "polibot/planner/hapf.hpp"
#include "polibot/planner/laplace.hpp"
#include "polibot/planner/local_planner.hpp"
#include "polibot/planner/mars_terrain.hpp"
#include "polibot/planner/planning_grid.hpp"

namespace pp = polibot::planner;

namespace {
// CPU time of this thread: the goals are "on one core", and the build machine is shared, so wall
// time would count other processes' load.
struct CpuClock {
  using time_point = double;  // ms
  static double now() {
    timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
  }
};
double ms_since(double t0) { return CpuClock::now() - t0; }

struct Problem {
  int rows = 0, cols = 0;
  std::vector<uint8_t> type;
  std::vector<double> phi;
};

Problem mars_problem(double size_m, uint64_t seed, pp::PlanningGrid* grid_out, double st[2],
                     double gl[2]) {
  pp::MarsTerrainParams p;
  p.seed = seed;
  p.size_m = size_m;
  p.min_start_goal_m = 0.6 * size_m;
  p.max_start_goal_m = 0.9 * size_m;
  p.blocking_crater_radius_m = 0.1 * size_m;
  p.crater_radius_max_m = std::min(14.0, 0.07 * size_m);
  const auto t = pp::generate_mars_scenario(p);
  const auto g = pp::make_planning_grid(t.dtm, 1, 20.0 * M_PI / 180.0);
  Problem pr;
  pr.rows = g.rows;
  pr.cols = g.cols;
  pr.type.assign(g.obstacle.size(), pp::kCellFree);
  pr.phi.assign(g.obstacle.size(), 0.0);
  for (size_t i = 0; i < g.obstacle.size(); ++i)
    if (g.obstacle[i]) pr.type[i] = pp::kCellObstacle;
  const size_t s = g.index(g.row_of(t.start_m[1]), g.col_of(t.start_m[0]));
  const size_t e = g.index(g.row_of(t.goal_m[1]), g.col_of(t.goal_m[0]));
  pr.type[s] = pp::kCellDirichlet;
  pr.phi[s] = 1e3;
  pr.type[e] = pp::kCellDirichlet;
  pr.phi[e] = -1e3;
  if (grid_out) *grid_out = g;
  if (st) {
    st[0] = t.start_m[0];
    st[1] = t.start_m[1];
    gl[0] = t.goal_m[0];
    gl[1] = t.goal_m[1];
  }
  return pr;
}

const char* verdict(bool ok) { return ok ? "MEETS" : "MISSES"; }
}  // namespace

int main(int argc, char** argv) {
  std::string json_path;
  double budget = 0.3;
  bool quick = false;
  std::string only;  // run one part: global, jacobi, local or movingai
  auto part = [&](const char* name) { return only.empty() || only == name; };
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--json") && i + 1 < argc)
      json_path = argv[++i];
    else if (!std::strcmp(argv[i], "--budget") && i + 1 < argc)
      budget = std::atof(argv[++i]);
    else if (!std::strcmp(argv[i], "--quick"))
      quick = true;
    else if (!std::strcmp(argv[i], "--only") && i + 1 < argc)
      only = argv[++i];
  }
  std::ostringstream js;
  js << "{\n";

  // 1. 680 x 680 global solve (170 m at 0.25 m).
  if (part("global")) {
    Problem p = mars_problem(170.0, 1, nullptr, nullptr, nullptr);
    pp::LaplaceSolver solver(p.rows, p.cols);
    pp::LaplaceSettings st;
    st.tolerance = 1e-10;
    std::vector<double> times;
    pp::SolveStats s;
    for (int k = 0; k < (quick ? 1 : 5); ++k) {
      std::vector<double> phi = p.phi;
      solver.invalidate_setup();  // time the full solve, setup included (it is reused otherwise)
      const auto t0 = CpuClock::now();
      s = solver.solve(p.rows, p.cols, p.type.data(), phi.data(), st);
      times.push_back(ms_since(t0));
    }
    std::sort(times.begin(), times.end());
    const double med = times[times.size() / 2];
    std::printf(
        "global solve %dx%d: %.1f ms median (%d PCG iterations, %d levels, residual %.2g, %d "
        "active cells)"
        "  goal <= 50 ms: %s\n",
        p.rows, p.cols, med, s.iterations, s.levels, s.relative_residual, s.active_cells,
        verdict(med <= 50));
    // The same solve to the looser tolerance used for the Jacobi comparison.
    std::vector<double> phi8 = p.phi;
    pp::LaplaceSettings st8 = st;
    st8.tolerance = 1e-8;
    solver.invalidate_setup();
    const auto t8 = CpuClock::now();
    const auto s8 = solver.solve(p.rows, p.cols, p.type.data(), phi8.data(), st8);
    const double ms8 = ms_since(t8);
    std::printf("global solve %dx%d to 1e-8: %.1f ms (%d iterations)\n", p.rows, p.cols, ms8,
                s8.iterations);
    js << "  \"global_solve_1e-8\": {\"ms\": " << ms8 << ", \"iterations\": " << s8.iterations
       << "},\n";
    js << "  \"global_solve\": {\"rows\": " << p.rows << ", \"cols\": " << p.cols
       << ", \"median_ms\": " << med << ", \"iterations\": " << s.iterations
       << ", \"relative_residual\": " << s.relative_residual
       << ", \"tolerance\": 1e-10, \"goal_ms\": 50},\n";
  }
  // 2. Fast solver vs Jacobi to the same tolerance (128 x 128, 32 m at 0.25 m).
  if (part("jacobi")) {
    Problem p = mars_problem(32.0, 2, nullptr, nullptr, nullptr);
    pp::LaplaceSettings st;
    st.tolerance = 1e-8;
    st.max_iterations = 50000000;
    std::vector<double> a = p.phi, b = p.phi;
    auto t0 = CpuClock::now();
    const auto sj = pp::solve_jacobi(p.rows, p.cols, p.type.data(), a.data(), st);
    const double jms = ms_since(t0);
    pp::LaplaceSolver solver(p.rows, p.cols);
    st.max_iterations = 400;
    std::vector<double> times;
    pp::SolveStats sm;
    for (int k = 0; k < 5; ++k) {
      b = p.phi;
      solver.invalidate_setup();
      t0 = CpuClock::now();
      sm = solver.solve(p.rows, p.cols, p.type.data(), b.data(), st);
      times.push_back(ms_since(t0));
    }
    std::sort(times.begin(), times.end());
    const double fms = times[2];
    double maxdiff = 0;
    for (size_t i = 0; i < a.size(); ++i) maxdiff = std::max(maxdiff, std::fabs(a[i] - b[i]));
    const double ratio = jms / fms;
    std::printf(
        "jacobi vs fast %dx%d to residual 1e-8: jacobi %.1f ms (%d sweeps), fast %.3f ms (%d its), "
        "ratio %.0fx, max |dphi| %.2g  goal >= 1000x: %s\n",
        p.rows, p.cols, jms, sj.iterations, fms, sm.iterations, ratio, maxdiff,
        verdict(ratio >= 1000));
    js << "  \"jacobi_ratio\": {\"rows\": " << p.rows << ", \"cols\": " << p.cols
       << ", \"jacobi_ms\": " << jms << ", \"jacobi_sweeps\": " << sj.iterations
       << ", \"fast_ms\": " << fms << ", \"fast_iterations\": " << sm.iterations
       << ", \"ratio\": " << ratio << ", \"max_abs_diff\": " << maxdiff << ", \"goal\": 1000},\n";
  }
  // 3. Local cycle on the default demo map.
  if (part("local")) {
    pp::PlanningGrid g;
    double st[2], gl[2];
    pp::MarsTerrainParams mp;
    const auto terr = pp::generate_mars_scenario(mp);
    g = pp::make_planning_grid(terr.dtm, 2, 20.0 * M_PI / 180.0);
    st[0] = terr.start_m[0];
    st[1] = terr.start_m[1];
    gl[0] = terr.goal_m[0];
    gl[1] = terr.goal_m[1];
    class NoSink : public pp::SinkageModel {
     public:
      double sinkage_m(double, double, int) const override { return 0; }
    } ns;
    pp::GlobalPlanner planner(g.rows, g.cols);
    const auto t0 = CpuClock::now();
    const auto plan = planner.plan(g, st, gl, {}, ns);
    const double plan_ms = ms_since(t0);
    if (!plan.best_path()) {
      std::printf("local cycle: global plan failed: %s\n", plan.detail.c_str());
      return 1;
    }
    const auto path = plan.best_path()->points;
    pp::LocalPlannerParams lp;
    lp.resolution_m = terr.dtm.resolution_m;
    if (const char* it = std::getenv("POLIBOT_BENCH_LOCAL_ITERATIONS"))
      lp.max_iterations = std::atoi(it);
    pp::LocalPlanner local(lp, 1024);
    local.set_global(&g, &planner, &path, gl, -1e3);
    // Patches: 40 m x 40 m of true heights around the rover (160 x 160 cells), every 5th cycle (2
    // Hz).
    std::vector<float> patch(160 * 160);
    std::vector<double> cyc;
    const int n = quick ? 200 : 1000;
    cyc.reserve(n);
    std::vector<double> cyc_patch, cyc_plain;  // cycles with / without a new terrain patch (2 Hz)
    cyc_patch.reserve(n);
    cyc_plain.reserve(n);
    uint64_t allocs = 0;
    for (int i = 0; i < n; ++i) {
      const auto& q = path[std::min(path.size() - 1, static_cast<size_t>(i) * path.size() / n)];
      pp::TerrainPatchView pv;
      if (i % 5 == 0) {
        const int r0 = terr.dtm.row_of(q[1]) - 80, c0 = terr.dtm.col_of(q[0]) - 80;
        for (int r = 0; r < 160; ++r)
          for (int c = 0; c < 160; ++c) {
            const bool in = terr.dtm.in_bounds(r0 + r, c0 + c);
            patch[r * 160 + c] = in ? terr.dtm.height_m[terr.dtm.index(r0 + r, c0 + c)] : -9999.f;
          }
        pv.origin_x_m = terr.dtm.x_of(c0);
        pv.origin_y_m = terr.dtm.y_of(r0);
        pv.resolution_m = terr.dtm.resolution_m;
        pv.rows = pv.cols = pv.row_stride = 160;
        pv.height_m = patch.data();
      }
      polibot::core::AllocationScope scope;
      const auto c0 = CpuClock::now();
      if (pv.height_m) {
        local.place(q[0], q[1]);
        local.ingest_patch(pv);
      }
      local.cycle(q[0], q[1]);
      // The first cycles touch the preallocated buffers for the first time (page faults): warm-up.
      if (i >= 5) {
        cyc.push_back(ms_since(c0) * 1000.0);
        (pv.height_m ? cyc_patch : cyc_plain).push_back(cyc.back());
        allocs += scope.allocations();
      }
    }
    std::vector<double> s = cyc;
    std::sort(s.begin(), s.end());
    const double p50 = s[s.size() / 2], p99 = s[static_cast<size_t>(0.99 * (s.size() - 1))],
                 mx = s.back();
    std::printf(
        "local cycle %dx%d window: p50 %.0f us, p99 %.0f us, max %.0f us, heap allocations %llu "
        "(global plan %dx%d took %.0f ms)  goal p99 <= 2000 us, 0 allocations: %s\n",
        local.cells(), local.cells(), p50, p99, mx, static_cast<unsigned long long>(allocs), g.rows,
        g.cols, plan_ms, verdict(p99 <= 2000 && allocs == 0));
    auto pct = [](std::vector<double> v, double q) {
      if (v.empty()) return 0.0;
      std::sort(v.begin(), v.end());
      return v[static_cast<size_t>(q * (v.size() - 1))];
    };
    std::printf(
        "  cycles with a new patch: p50 %.0f us p99 %.0f us; without: p50 %.0f us p99 %.0f us\n",
        pct(cyc_patch, 0.5), pct(cyc_patch, 0.99), pct(cyc_plain, 0.5), pct(cyc_plain, 0.99));
    js << "  \"local_cycle\": {\"cells\": " << local.cells() << ", \"p50_us\": " << p50
       << ", \"p99_us\": " << p99 << ", \"max_us\": " << mx << ", \"allocations\": " << allocs
       << ", \"cycles\": " << n << ", \"goal_p99_us\": 2000, \"demo_global_plan_ms\": " << plan_ms
       << "},\n";
  }
  // 4. Planning benchmark vs OMPL on the shipped maps (the bench subcommand of polibot-plan).
  js << "  \"movingai\": [";
  const char* maps[] = {"wall_gap",        "zigzag",          "rooms",
                        "unsolvable_wall", "unsolvable_ring", "unsolvable_diagonal"};
  bool first = true;
  for (const char* m : maps) {
    if (!part("movingai")) break;
    const std::string base = std::string(POLIBOT_SOURCE_DIR) + "/tests/onboard/planner/data/" + m;
    const std::string out = (std::filesystem::temp_directory_path() / ("polibot_bench_planner_" + std::string(m) + ".json")).string();
    std::vector<std::string> a = {"bench",  "bench", "--map",    base + ".map",
                                  "--json", out,     "--budget", std::to_string(budget)};
    std::vector<char*> av;
    for (auto& s : a) av.push_back(s.data());
    std::printf("--- %s (OMPL budget %.2f s per query)\n", m, budget);
    polibot::plan_tool::Args args(static_cast<int>(av.size()), av.data(), 2);
    polibot::plan_tool::cmd_bench(args);
    std::ifstream in(out);
    std::stringstream ss;
    ss << in.rdbuf();
    js << (first ? "" : ",") << "\n    " << ss.str();
    first = false;
  }
  js << "  ]\n}\n";
  if (!json_path.empty()) std::ofstream(json_path) << js.str();
  return 0;
}
