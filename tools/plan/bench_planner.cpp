// polibot-bench-planner: speed and quality of the planner (issues 6, 13, 20).
// All times are CPU time of the benchmark thread (CLOCK_THREAD_CPUTIME_ID). Work units (issue 13):
// one WU = one 9-point Jacobi sweep (Eq. 3.50) over the same grid, timed in the same run, so that
// the ratios do not move with the machine; absolute times are printed beside them.
//   grids: per grid (680² synthetic Mars, a 1000x1400 DEM-sized Mars crop, a 512² 40 % random
//          field) the sweep, the global solve (ours and hypre BoomerAMG-PCG side by side, max |Δφ|
//          between them), the whole global plan (solve + streamlines + costs)
//   jacobi: fast solver vs plain Jacobi to the same residual on 128² and 256²
//   local:  local cycle p50/p99/max and heap allocations
//   movingai, hard: HAPF (raw and string-pulled) vs the optimal grid path and OMPL RRT*/PRM*/BIT*
//          on the shipped MovingAI maps and on generated dense random / maze maps
#include <time.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "hypre_laplace.hpp"
#include "plan_commands.hpp"
#include "polibot/core/alloc_counter.hpp"
#include "polibot/maps/hard_maps.hpp"
#include "polibot/maps/mars_terrain.hpp"
#include "polibot/maps/terrain_analysis.hpp"
#include "polibot/msgs/terrain_patch_view.hpp"
#include "polibot/planner/backbone.hpp"
#include "polibot/planner/hapf.hpp"
#include "polibot/planner/laplace.hpp"
#include "polibot/planner/local_planner.hpp"
#include "polibot/planner/planning_grid.hpp"
#include "polibot/planner/traversability.hpp"

namespace pp = polibot::planner;
namespace maps = polibot::maps;
namespace msgs = polibot::msgs;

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
  maps::MarsTerrainParams p;
  p.seed = seed;
  p.size_m = size_m;
  p.min_start_goal_m = 0.6 * size_m;
  p.max_start_goal_m = 0.9 * size_m;
  p.blocking_crater_radius_m = 0.1 * size_m;
  p.crater_radius_max_m = std::min(14.0, 0.07 * size_m);
  const auto t = maps::generate_mars_scenario(p);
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

// A planning case: grid, endpoints, and the Laplace problem on the planner's solve domain (the
// start's component without its dead ends, as GlobalPlanner::plan builds it).
struct Case {
  std::string name;
  pp::PlanningGrid grid;
  double st[2] = {0, 0}, gl[2] = {0, 0};
  Problem prob;
};

void build_problem(Case* c) {
  const auto& g = c->grid;
  const int sr = g.row_of(c->st[1]), sc = g.col_of(c->st[0]);
  const int gr = g.row_of(c->gl[1]), gc = g.col_of(c->gl[0]);
  std::vector<uint8_t> trav, comp, live(g.obstacle.size());
  std::vector<int32_t> stack;
  pp::traversable_mask(g, pp::TraversabilityRule{}, &trav);
  pp::flood_component(trav, g.rows, g.cols, sr, sc, &comp, &stack);
  pp::BackboneFinder bb(g.obstacle.size());
  bb.find(comp.data(), g.rows, g.cols, static_cast<int32_t>(g.index(sr, sc)),
          static_cast<int32_t>(g.index(gr, gc)), live.data());
  Problem& p = c->prob;
  p.rows = g.rows;
  p.cols = g.cols;
  p.type.assign(g.obstacle.size(), pp::kCellObstacle);
  p.phi.assign(g.obstacle.size(), 0.0);
  for (size_t i = 0; i < live.size(); ++i)
    if (live[i]) p.type[i] = pp::kCellFree;
  p.type[g.index(sr, sc)] = p.type[g.index(gr, gc)] = pp::kCellDirichlet;
  p.phi[g.index(sr, sc)] = 1e3;
  p.phi[g.index(gr, gc)] = -1e3;
}

// Endpoints on the largest component: its cells nearest the lower-left and the upper-right corner.
void extreme_endpoints(Case* c) {
  const auto& g = c->grid;
  std::vector<int32_t> labels;
  const int n = maps::label_components(g.obstacle, g.rows, g.cols, &labels);
  std::vector<int> size(static_cast<size_t>(std::max(n, 1)), 0);
  for (int32_t l : labels)
    if (l >= 0) ++size[l];
  const int big = static_cast<int>(std::max_element(size.begin(), size.end()) - size.begin());
  long lo = -1, hi = -1;
  for (size_t i = 0; i < labels.size(); ++i) {
    if (labels[i] != big) continue;
    const long k = static_cast<long>(i / g.cols + i % g.cols);
    if (lo < 0 || k < static_cast<long>(lo / g.cols + lo % g.cols)) lo = static_cast<long>(i);
    if (hi < 0 || k > static_cast<long>(hi / g.cols + hi % g.cols)) hi = static_cast<long>(i);
  }
  c->st[0] = (lo % g.cols + 0.5) * g.resolution_m;
  c->st[1] = (lo / g.cols + 0.5) * g.resolution_m;
  c->gl[0] = (hi % g.cols + 0.5) * g.resolution_m;
  c->gl[1] = (hi / g.cols + 0.5) * g.resolution_m;
}

Case mars_case(double size_m, uint64_t seed) {
  Case c;
  c.name = "mars" + std::to_string(static_cast<int>(size_m / 0.25));
  mars_problem(size_m, seed, &c.grid, c.st, c.gl);
  build_problem(&c);
  return c;
}

// A 1000 x 1400 crop (250 m x 350 m at 0.25 m) of a 350 m synthetic Mars map: the size of a
// 10 m USGS DEM tile (979 x 1400).
Case dem_case() {
  maps::MarsTerrainParams p;
  p.seed = 3;
  p.size_m = 350.0;
  p.n_craters = 40;
  p.n_rock_fields = 20;
  const auto t = maps::generate_mars_scenario(p);
  maps::Dtm d = t.dtm;
  const int rows = 1000;
  d.rows = rows;
  d.height_m.resize(static_cast<size_t>(rows) * d.cols);
  d.known.resize(d.height_m.size());
  d.material.resize(d.height_m.size());
  Case c;
  c.name = "dem1000x1400";
  c.grid = pp::make_planning_grid(d, 1, 20.0 * M_PI / 180.0);
  extreme_endpoints(&c);
  build_problem(&c);
  return c;
}

Case random_case(int n, double density, uint64_t seed) {
  Case c;
  c.name = "random" + std::to_string(n) + "-" + std::to_string(static_cast<int>(density * 100));
  c.grid = pp::make_planning_grid(maps::random_obstacle_map(n, n, density, seed), n, n, 1.0);
  extreme_endpoints(&c);
  build_problem(&c);
  return c;
}

class NoSink : public pp::SinkageModel {
 public:
  double sinkage_m(double, double, int) const override { return 0; }
};

double median_of(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// One grid: sweep (the WU), our solve, BoomerAMG, the whole plan. Returns the JSON object.
std::string bench_grid(Case& c, bool quick) {
  const Problem& p = c.prob;
  const int reps = quick ? 1 : 3;
  // The work unit: one Jacobi sweep over this grid (median of reps x 10 sweeps).
  pp::JacobiReference jac(p.rows, p.cols, p.type.data(), p.phi.data());
  std::vector<double> sw;
  for (int k = 0; k < reps; ++k) {
    const auto t0 = CpuClock::now();
    jac.sweeps(10);
    sw.push_back(ms_since(t0) / 10);
  }
  const double sweep_ms = median_of(sw);
  // Our solver with its setup, to 1e-10, no work bound (400 PCG iterations at most).
  pp::LaplaceSolver solver(p.rows, p.cols);
  pp::LaplaceSettings st;
  st.tolerance = 1e-10;
  // Median CPU time of `reps` solves from the same start, setup included.
  auto time_solve = [&](const pp::LaplaceSettings& settings, std::vector<double>* field,
                        pp::SolveStats* stats) {
    std::vector<double> t;
    for (int k = 0; k < reps; ++k) {
      *field = p.phi;
      solver.invalidate_setup();
      const auto t0 = CpuClock::now();
      *stats = solver.solve(p.rows, p.cols, p.type.data(), field->data(), settings);
      t.push_back(ms_since(t0));
    }
    return median_of(t);
  };
  pp::SolveStats s;
  std::vector<double> ours;
  const double solve_ms = time_solve(st, &ours, &s);
  // The planner's own settings: work bound and the sparse direct fallback (HapfParams default).
  pp::LaplaceSettings sp = pp::HapfParams::default_solver();
  sp.tolerance = 1e-10;
  pp::SolveStats sps;
  std::vector<double> ours_p;
  const double psolve_ms = time_solve(sp, &ours_p, &sps);
  // Independent residual of the planner-settings field (the operator rebuilt from the types).
  const double sps_check =
      pp::laplace_relative_residual(p.rows, p.cols, p.type.data(), ours_p.data());
  if (sps.converged) ours = ours_p;  // the agreement check uses the converged field
  // BoomerAMG-PCG on the same operator and criterion.
  std::vector<double> amg = p.phi;
  const auto h = polibot::plan_tool::hypre_boomeramg_solve(p.rows, p.cols, p.type.data(),
                                                           amg.data(), 1e-10, 400);
  double diff = 0;
  for (size_t i = 0; i < amg.size(); ++i) diff = std::max(diff, std::fabs(amg[i] - ours[i]));
  const double amg_ms = h.setup_ms + h.solve_ms;
  // The whole global plan (component, backbone, bounded solve, streamlines, costs, fallback).
  pp::GlobalPlanner planner(c.grid.rows, c.grid.cols);
  NoSink ns;
  std::vector<double> pt;
  pp::GlobalPlan plan;
  for (int k = 0; k < reps; ++k) {
    const auto t0 = CpuClock::now();
    plan = planner.plan(c.grid, c.st, c.gl, {}, ns);
    pt.push_back(ms_since(t0));
  }
  const double plan_ms = median_of(pt);
  const auto* best = plan.best_path();
  const char* method = best ? pp::path_method_name(best->method) : "-";
  std::printf(
      "%-13s %4dx%-4d %8d active | sweep %7.3f ms | ours %9.1f ms = %7.0f WU (%3d its, res %.1e) "
      "| planner settings %8.1f ms = %6.0f WU (%s, %d its, res %.1e, recomputed %.1e) "
      "| BoomerAMG %9.1f ms = %7.0f WU (%3d its, res %.1e, setup %.0f ms) max|dphi| %.1e | plan "
      "%8.1f ms = %6.0f WU %s (%s, solve %s)\n",
      c.name.c_str(), p.rows, p.cols, s.active_cells, sweep_ms, solve_ms, solve_ms / sweep_ms,
      s.iterations, s.relative_residual, psolve_ms, psolve_ms / sweep_ms,
      pp::solve_method_name(sps.method), sps.iterations, sps.relative_residual, sps_check, amg_ms,
      amg_ms / sweep_ms, h.iterations, h.relative_residual, h.setup_ms, diff, plan_ms,
      plan_ms / sweep_ms, pp::plan_status_name(plan.status), method,
      pp::solve_method_name(plan.solve.method));
  std::ostringstream js;
  js << "{\"name\": \"" << c.name << "\", \"rows\": " << p.rows << ", \"cols\": " << p.cols
     << ", \"active_cells\": " << s.active_cells << ", \"sweep_ms\": " << sweep_ms
     << ", \"solve\": {\"solve_ms\": " << solve_ms
     << ", \"solve_work_units\": " << solve_ms / sweep_ms
     << ", \"solver_estimated_work_units\": " << s.work_units
     << ", \"iterations\": " << s.iterations << ", \"residual\": " << s.relative_residual
     << ", \"tolerance\": 1e-10, \"levels\": " << s.levels
     << "}, \"solve_planner_settings\": {\"solve_ms\": " << psolve_ms
     << ", \"solve_work_units\": " << psolve_ms / sweep_ms << ", \"method\": \""
     << pp::solve_method_name(sps.method) << "\", \"iterations\": " << sps.iterations
     << ", \"residual\": " << sps.relative_residual << ", \"residual_recomputed\": " << sps_check
     << ", \"solver_estimated_work_units\": " << sps.work_units
     << ", \"max_work_units\": " << sp.max_work_units
     << ", \"direct_factor_nonzeros\": " << sps.direct_factor_nonzeros
     << "}, \"boomeramg\": {\"ms\": " << amg_ms << ", \"setup_ms\": " << h.setup_ms
     << ", \"solve_ms\": " << h.solve_ms << ", \"work_units\": " << amg_ms / sweep_ms
     << ", \"iterations\": " << h.iterations << ", \"residual\": " << h.relative_residual
     << ", \"max_abs_diff_vs_ours\": " << diff << "}, \"plan\": {\"plan_ms\": " << plan_ms
     << ", \"plan_work_units\": " << plan_ms / sweep_ms << ", \"status\": \""
     << pp::plan_status_name(plan.status) << "\", \"method\": \"" << method
     << "\", \"component_cells\": " << plan.component_cells
     << ", \"backbone_cells\": " << plan.backbone_cells << ", \"solve_method\": \""
     << pp::solve_method_name(plan.solve.method) << "\""
     << ", \"solve_iterations\": " << plan.solve.iterations
     << ", \"solve_residual\": " << plan.solve.relative_residual << "}}";
  return js.str();
}

const char* kUsage =
    "usage: polibot-bench-planner [--json FILE] [--budget S] [--quick] "
    "[--only grids|jacobi|local|movingai|hard]\n"
    "  --json FILE  also write the results as JSON\n"
    "  --budget S   OMPL planning time per query (default 0.3 s)\n"
    "  --quick      one repetition, shorter runs (no 256^2 Jacobi, 8 queries per hard map)\n"
    "  --only PART  run one part\n"
    "Times are thread CPU time; WU = one 9-point Jacobi sweep over the same grid, same run.\n";
}  // namespace

int main(int argc, char** argv) {
  std::string json_path;
  double budget = 0.3;
  bool quick = false;
  std::string only;  // run one part: global, jacobi, local or movingai
  auto part = [&](const char* name) { return only.empty() || only == name; };
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--help") || !std::strcmp(argv[i], "-h")) {
      std::fputs(kUsage, stdout);
      return 0;
    }
    if (!std::strcmp(argv[i], "--json") && i + 1 < argc)
      json_path = argv[++i];
    else if (!std::strcmp(argv[i], "--budget") && i + 1 < argc)
      budget = std::atof(argv[++i]);
    else if (!std::strcmp(argv[i], "--quick"))
      quick = true;
    else if (!std::strcmp(argv[i], "--only") && i + 1 < argc)
      only = argv[++i];
    else {
      std::fprintf(stderr, "polibot-bench-planner: unknown argument %s\n%s", argv[i], kUsage);
      return 2;
    }
  }
  std::setvbuf(stdout, nullptr, _IOLBF, 0);  // progress lines as they come (long runs)
  polibot::plan_tool::hypre_init(&argc, &argv);
  std::ostringstream js;
  js << "{\n";

  // 1. Grids: WU, solve (ours / BoomerAMG), plan.
  if (part("grids")) {
    std::vector<std::string> objs;
    {
      Case c = mars_case(170.0, 1);
      objs.push_back(bench_grid(c, quick));
    }
    {
      Case c = random_case(512, 0.40, 1);
      objs.push_back(bench_grid(c, quick));
    }
    {
      Case c = dem_case();
      objs.push_back(bench_grid(c, quick));
    }
    js << "  \"grids\": [";
    for (size_t i = 0; i < objs.size(); ++i) js << (i ? ",\n    " : "\n    ") << objs[i];
    js << "\n  ],\n";
  }
  // 2. Fast solver vs Jacobi to the same tolerance (128², 32 m and 256², 64 m at 0.25 m).
  if (part("jacobi")) {
    js << "  \"jacobi_ratio\": [";
    bool first_j = true;
    for (double size_m : {32.0, 64.0}) {
      if (quick && size_m > 32) break;
      Problem p = mars_problem(size_m, 2, nullptr, nullptr, nullptr);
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
      const double fms = median_of(times);
      double maxdiff = 0;
      for (size_t i = 0; i < a.size(); ++i) maxdiff = std::max(maxdiff, std::fabs(a[i] - b[i]));
      const double ratio = jms / fms;
      const double goal = p.rows >= 256 ? 10000 : 1000;
      std::printf(
          "jacobi vs fast %dx%d to residual 1e-8: jacobi %.1f ms (%d sweeps), fast %.3f ms (%d "
          "its, %.0f WU), ratio %.0fx, max |dphi| %.2g  goal >= %.0fx: %s\n",
          p.rows, p.cols, jms, sj.iterations, fms, sm.iterations,
          fms / (jms / std::max(1, sj.iterations)), ratio, maxdiff, goal, verdict(ratio >= goal));
      js << (first_j ? "\n" : ",\n") << "    {\"rows\": " << p.rows << ", \"cols\": " << p.cols
         << ", \"jacobi_ms\": " << jms << ", \"jacobi_sweeps\": " << sj.iterations
         << ", \"fast_ms\": " << fms << ", \"fast_iterations\": " << sm.iterations
         << ", \"ratio\": " << ratio << ", \"max_abs_diff\": " << maxdiff << ", \"goal\": " << goal
         << "}";
      first_j = false;
    }
    js << "\n  ],\n";
  }
  // 3. Local cycle on the default demo map.
  if (part("local")) {
    pp::PlanningGrid g;
    double st[2], gl[2];
    maps::MarsTerrainParams mp;
    const auto terr = maps::generate_mars_scenario(mp);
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
    constexpr int kCells = msgs::kPatchMaxCells;
    std::vector<float> patch(kCells * kCells);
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
        const int r0 = terr.dtm.row_of(q[1]) - kCells / 2, c0 = terr.dtm.col_of(q[0]) - kCells / 2;
        for (int r = 0; r < kCells; ++r)
          for (int c = 0; c < kCells; ++c) {
            const bool in = terr.dtm.in_bounds(r0 + r, c0 + c);
            patch[r * kCells + c] =
                in ? terr.dtm.height_m[terr.dtm.index(r0 + r, c0 + c)] : msgs::kUnknownHeight;
          }
        pv.origin_x_m = terr.dtm.x_of(c0);
        pv.origin_y_m = terr.dtm.y_of(r0);
        pv.resolution_m = terr.dtm.resolution_m;
        pv.rows = pv.cols = pv.row_stride = kCells;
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
    const std::string out = (std::filesystem::temp_directory_path() /
                             ("polibot_bench_planner_" + std::string(m) + ".json"))
                                .string();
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
  js << "  ],\n";
  // 5. Generated hard maps (issue 20): a 512² 40 % random field and a 257² perfect maze.
  js << "  \"hard\": [";
  first = true;
  const std::vector<std::vector<std::string>> hard = {
      {"--random", "512", "--density", "0.4", "--seed", "1"}, {"--maze", "257", "--seed", "1"}};
  for (const auto& h : hard) {
    if (!part("hard")) break;
    const std::string out =
        (std::filesystem::temp_directory_path() / ("polibot_bench_planner_hard_" + h[1] + ".json"))
            .string();
    std::vector<std::string> a = {"bench",  "bench", "--queries", quick ? "8" : "20",
                                  "--json", out,     "--budget",  std::to_string(budget)};
    a.insert(a.end(), h.begin(), h.end());
    std::vector<char*> av;
    for (auto& s : a) av.push_back(s.data());
    std::printf("--- %s %s (OMPL budget %.2f s per query)\n", h[0].c_str(), h[1].c_str(), budget);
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
