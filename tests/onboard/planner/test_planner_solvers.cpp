// Issue 20/13 additions to the planner algorithms: the sparse direct fallback of the Laplace
// solver on a dense random field (against the Jacobi reference and the operator's own residual),
// the work bound, the backbone (dead ends removed exactly), and string pulling within the rule.
#include <gtest/gtest.h>

#include <cmath>

#include "polibot/maps/hard_maps.hpp"
#include "polibot/planner/backbone.hpp"
#include "polibot/planner/laplace.hpp"
#include "polibot/planner/path_shortening.hpp"
#include "polibot/planner/traversability.hpp"

namespace pp = polibot::planner;
namespace maps = polibot::maps;

namespace {
// A 40 % random field (near the percolation threshold) with Dirichlet cells at the two ends of its
// largest connected stretch.
struct Field {
  int n = 64;
  std::vector<uint8_t> obs, type;
  std::vector<double> phi;
  int s = -1, g = -1;
};

Field dense_field(int n, uint64_t seed) {
  Field f;
  f.n = n;
  f.obs = maps::random_obstacle_map(n, n, 0.40, seed);
  const auto grid = pp::make_planning_grid(f.obs, n, n, 1.0);
  std::vector<uint8_t> trav, comp;
  std::vector<int32_t> stack;
  pp::traversable_mask(grid, {}, &trav);
  // Start: the first free cell whose component is large; goal: that component's farthest cell.
  for (int i = 0; i < n * n && f.g < 0; ++i) {
    if (!trav[i]) continue;
    if (pp::flood_component(trav, n, n, i / n, i % n, &comp, &stack) < n * n / 10) continue;
    f.s = i;
    for (int j = n * n - 1; j > i; --j)
      if (comp[j]) {
        f.g = j;
        break;
      }
  }
  f.type.assign(n * n, pp::kCellFree);
  f.phi.assign(n * n, 0.0);
  for (int i = 0; i < n * n; ++i)
    if (f.obs[i]) f.type[i] = pp::kCellObstacle;
  f.type[f.s] = f.type[f.g] = pp::kCellDirichlet;
  f.phi[f.s] = 1e3;
  f.phi[f.g] = -1e3;
  return f;
}
}  // namespace

TEST(PlannerSolvers, SparseCholeskyFallbackAgreesWithJacobi) {
  Field f = dense_field(48, 3);
  ASSERT_GE(f.g, 0);
  pp::LaplaceSettings st;
  st.tolerance = 1e-10;
  st.max_iterations = 4;  // far too few for the multigrid PCG alone
  st.direct_max_cells = 100000;
  std::vector<double> fast = f.phi, ref = f.phi;
  pp::LaplaceSolver solver(f.n, f.n);
  const auto s = solver.solve(f.n, f.n, f.type.data(), fast.data(), st);
  EXPECT_EQ(s.method, pp::SolveMethod::kSparseCholesky);
  EXPECT_TRUE(s.converged);
  EXPECT_GT(s.direct_factor_nonzeros, 0);
  EXPECT_LE(pp::laplace_relative_residual(f.n, f.n, f.type.data(), fast.data()), 1e-10);
  pp::LaplaceSettings js;
  js.tolerance = 1e-9;
  js.max_iterations = 20000000;
  const auto sj = pp::solve_jacobi(f.n, f.n, f.type.data(), ref.data(), js);
  ASSERT_TRUE(sj.converged);
  double diff = 0;
  for (size_t i = 0; i < ref.size(); ++i) diff = std::max(diff, std::fabs(ref[i] - fast[i]));
  EXPECT_LT(diff, 1e-3);  // Jacobi to 1e-9 relative residual: its own error dominates
}

TEST(PlannerSolvers, WorkBoundStopsThePcgAndSaysSo) {
  Field f = dense_field(48, 4);
  ASSERT_GE(f.g, 0);
  pp::LaplaceSettings st;
  st.tolerance = 1e-14;
  st.max_work_units = 40;
  pp::LaplaceSolver solver(f.n, f.n);
  const auto s = solver.solve(f.n, f.n, f.type.data(), f.phi.data(), st);
  EXPECT_LE(s.work_units, 40.0);
  EXPECT_GT(s.iterations, 0);
  EXPECT_FALSE(s.converged);
  EXPECT_TRUE(s.budget_exhausted);
  EXPECT_EQ(s.method, pp::SolveMethod::kMultigridPcg);
}

// The dead ends hang from one articulation cell: solving without them and filling them with that
// cell's value gives the same field as solving on the whole component.
TEST(PlannerSolvers, BackboneFieldEqualsTheFullComponentField) {
  Field f = dense_field(40, 5);
  ASSERT_GE(f.g, 0);
  const auto grid = pp::make_planning_grid(f.obs, f.n, f.n, 1.0);
  std::vector<uint8_t> trav, comp, live(f.n * f.n);
  std::vector<int32_t> stack;
  pp::traversable_mask(grid, {}, &trav);
  const int nc = pp::flood_component(trav, f.n, f.n, f.s / f.n, f.s % f.n, &comp, &stack);
  pp::BackboneFinder bb(f.n * f.n);
  const int nl = bb.find(comp.data(), f.n, f.n, f.s, f.g, live.data());
  ASSERT_GT(nl, 0);
  EXPECT_LT(nl, nc);  // a dense field has dead ends
  EXPECT_TRUE(live[f.s]);
  EXPECT_TRUE(live[f.g]);
  pp::LaplaceSettings st;
  st.tolerance = 1e-13;
  st.direct_max_cells = 100000;
  st.max_iterations = 1;  // straight to the exact direct solve, on both domains
  std::vector<double> full = f.phi, back = f.phi;
  std::vector<uint8_t> tb = f.type;
  for (int i = 0; i < f.n * f.n; ++i)
    if (!live[i]) tb[i] = pp::kCellObstacle;
  pp::LaplaceSolver a(f.n, f.n), b(f.n, f.n);
  ASSERT_TRUE(a.solve(f.n, f.n, f.type.data(), full.data(), st).converged);
  ASSERT_TRUE(b.solve(f.n, f.n, tb.data(), back.data(), st).converged);
  bb.fill_dead(live.data(), back.data());
  double diff = 0;
  for (int i = 0; i < f.n * f.n; ++i)
    if (comp[i]) diff = std::max(diff, std::fabs(full[i] - back[i]));
  EXPECT_LT(diff, 1e-6);
}

TEST(PlannerSolvers, StringPullingShortensWithinTheClearance) {
  // An L-shaped staircase through open ground next to a wall: pulling makes it nearly straight,
  // never closer to the wall than the input was.
  const int n = 40;
  std::vector<uint8_t> obs(n * n, 0);
  for (int c = 0; c < 30; ++c) obs[20 * n + c] = 1;  // wall along row 20, open at the right
  const auto g = pp::make_planning_grid(obs, n, n, 1.0);
  std::vector<std::array<double, 2>> stairs;
  for (int k = 0; k <= 15; ++k) {  // (5.5, 5.5) -> (20.5, 5.5) -> ... zig-zag up to row 15
    stairs.push_back({5.5 + k, 5.5 + (k / 2) * 1.0});
  }
  const double before = pp::polyline_min_clearance_cells(g, stairs);
  pp::ShortenStats st;
  const auto out = pp::shorten_path(g, stairs, 1.0, &st);
  EXPECT_LT(st.length_out_m, st.length_in_m);
  EXPECT_LT(out.size(), stairs.size());
  EXPECT_EQ(out.front(), stairs.front());
  EXPECT_EQ(out.back(), stairs.back());
  EXPECT_GE(pp::polyline_min_clearance_cells(g, out), std::min(1.0, before) - 1e-6);
  // Through a gap: a detour around the wall end stays a detour (the straight line is blocked).
  std::vector<std::array<double, 2>> detour = {
      {5.5, 10.5}, {33.5, 18.5}, {33.5, 22.5}, {5.5, 30.5}};
  const auto d2 = pp::shorten_path(g, detour, 1.0);
  EXPECT_GE(d2.size(), 3u);
  EXPECT_GE(pp::polyline_min_clearance_cells(g, d2), 1.0 - 1e-6);
}
