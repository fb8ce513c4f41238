// The fast Laplace solver against the thesis's Jacobi iteration (Eq. 3.50), convergence, warm
// start, unreachable cells, and zero allocations per solve.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <string>

#include "polibot/core/alloc_counter.hpp"
#include "polibot/planner/laplace.hpp"

namespace pp = polibot::planner;

namespace {
struct Problem {
  int rows, cols;
  std::vector<uint8_t> type;
  std::vector<double> phi;
};

// Random blocky obstacles, a source and a sink.
Problem make_problem(int rows, int cols, uint64_t seed, double density) {
  Problem p{rows, cols, std::vector<uint8_t>(rows * cols, pp::kCellFree),
            std::vector<double>(rows * cols, 0.0)};
  std::mt19937_64 rng(seed);
  const int n_blocks = static_cast<int>(density * rows * cols / 9);
  for (int k = 0; k < n_blocks; ++k) {
    const int r = static_cast<int>(rng() % rows), c = static_cast<int>(rng() % cols);
    for (int dr = 0; dr < 3; ++dr)
      for (int dc = 0; dc < 3; ++dc)
        if (r + dr < rows && c + dc < cols) p.type[(r + dr) * cols + c + dc] = pp::kCellObstacle;
  }
  const int s = (rows / 5) * cols + cols / 5, g = (4 * rows / 5) * cols + 4 * cols / 5;
  p.type[s] = pp::kCellDirichlet;
  p.phi[s] = 1e3;
  p.type[g] = pp::kCellDirichlet;
  p.phi[g] = -1e3;
  return p;
}
}  // namespace

TEST(Laplace, MultigridPcgAgreesWithJacobi) {
  Problem a = make_problem(48, 40, 3, 0.12);
  Problem b = a;
  pp::LaplaceSettings st;
  st.tolerance = 1e-9;
  st.max_iterations = 2000000;
  const auto sj = pp::solve_jacobi(a.rows, a.cols, a.type.data(), a.phi.data(), st);
  ASSERT_TRUE(sj.converged);
  pp::LaplaceSolver solver(64, 64);
  st.max_iterations = 200;
  const auto sm = solver.solve(b.rows, b.cols, b.type.data(), b.phi.data(), st);
  ASSERT_TRUE(sm.converged);
  EXPECT_LT(sm.iterations, sj.iterations / 100);
  double max_diff = 0;
  for (size_t i = 0; i < a.phi.size(); ++i)
    max_diff = std::max(max_diff, std::fabs(a.phi[i] - b.phi[i]));
  // Both satisfy ||r|| <= 1e-9 ||b||; the fields agree to a small fraction of the 2000 range.
  EXPECT_LT(max_diff, 1e-3);
}

TEST(Laplace, ConvergesToTightToleranceOnLargeGrid) {
  Problem p = make_problem(300, 280, 5, 0.15);
  pp::LaplaceSolver solver(300, 300);
  pp::LaplaceSettings st;
  st.tolerance = 1e-10;
  const auto s = solver.solve(p.rows, p.cols, p.type.data(), p.phi.data(), st);
  EXPECT_TRUE(s.converged);
  EXPECT_LE(s.relative_residual, 1e-10);
  EXPECT_GT(s.levels, 2);
  EXPECT_NEAR(pp::laplace_relative_residual(p.rows, p.cols, p.type.data(), p.phi.data()),
              s.relative_residual, 1e-11);
  for (double v : p.phi) {
    ASSERT_TRUE(std::isfinite(v));
    ASSERT_LE(v, 1e3 + 1e-6);  // maximum principle
    ASSERT_GE(v, -1e3 - 1e-6);
  }
}

TEST(Laplace, WarmStartNeedsFewerIterations) {
  Problem p = make_problem(120, 120, 9, 0.1);
  pp::LaplaceSolver solver(120, 120);
  pp::LaplaceSettings st;
  const auto cold = solver.solve(p.rows, p.cols, p.type.data(), p.phi.data(), st);
  // Perturb one Dirichlet value slightly: the previous field is a good start.
  for (size_t i = 0; i < p.type.size(); ++i)
    if (p.type[i] == pp::kCellDirichlet && p.phi[i] > 0) p.phi[i] = 990.0;
  const auto warm = solver.solve(p.rows, p.cols, p.type.data(), p.phi.data(), st);
  EXPECT_TRUE(warm.converged);
  EXPECT_LT(warm.iterations, cold.iterations);
}

TEST(Laplace, UnreachableCellsAreZeroAndNotSolved) {
  Problem p = make_problem(20, 20, 1, 0.0);
  // Closed box around (10..14, 10..14) interior.
  for (int i = 9; i <= 15; ++i) {
    p.type[9 * 20 + i] = p.type[15 * 20 + i] = pp::kCellObstacle;
    p.type[i * 20 + 9] = p.type[i * 20 + 15] = pp::kCellObstacle;
  }
  p.phi[12 * 20 + 12] = 123.0;  // garbage warm start inside
  pp::LaplaceSolver solver(20, 20);
  const auto s = solver.solve(20, 20, p.type.data(), p.phi.data(), {});
  EXPECT_TRUE(s.converged);
  EXPECT_EQ(p.phi[12 * 20 + 12], 0.0);
  EXPECT_FALSE(solver.reached(12, 12));
  EXPECT_TRUE(solver.reached(2, 2));
}

TEST(Laplace, SolveDoesNotAllocate) {
  Problem p = make_problem(160, 160, 11, 0.1);
  pp::LaplaceSolver solver(160, 160);
  solver.solve(p.rows, p.cols, p.type.data(), p.phi.data(), {});
  polibot::core::AllocationScope scope;
  solver.solve(p.rows, p.cols, p.type.data(), p.phi.data(), {});
  EXPECT_EQ(scope.allocations(), 0u);
}

// The progress hook (issue 13 item 5): the setup once, then one report per PCG iteration with
// its residual; the last one is the residual the solve returns. No allocation either.
TEST(Laplace, ProgressHookReportsTheSetupAndEveryIteration) {
  struct Seen {
    int setups = 0, iterations = 0, last_step = -1;
    double last_residual = -1;
  } seen;
  pp::LaplaceSettings st;
  st.progress = {[](void* u, const char* phase, int step, int, double value) {
                   Seen& s = *static_cast<Seen*>(u);
                   if (std::strcmp(phase, "multigrid setup") == 0) ++s.setups;
                   if (std::strcmp(phase, "PCG") != 0) return;
                   ++s.iterations;
                   s.last_step = step;
                   s.last_residual = value;
                 },
                 &seen};
  Problem p = make_problem(96, 96, 5, 0.1);
  pp::LaplaceSolver solver(96, 96);
  const auto s = solver.solve(p.rows, p.cols, p.type.data(), p.phi.data(), st);
  ASSERT_TRUE(s.converged);
  EXPECT_EQ(seen.setups, 1);
  EXPECT_EQ(seen.iterations, s.iterations);
  EXPECT_EQ(seen.last_step, s.iterations);
  EXPECT_DOUBLE_EQ(seen.last_residual, s.relative_residual);
  polibot::core::AllocationScope scope;
  solver.solve(p.rows, p.cols, p.type.data(), p.phi.data(), st);  // setup reused: no report
  EXPECT_EQ(scope.allocations(), 0u);
  EXPECT_EQ(seen.setups, 1);
}

TEST(Laplace, ReusedSetupGivesTheSameFieldAsAFreshSolver) {
  Problem p = make_problem(90, 70, 13, 0.15);
  pp::LaplaceSolver reused(90, 90);
  std::vector<double> first = p.phi;
  reused.solve(p.rows, p.cols, p.type.data(), first.data(), {});
  // New Dirichlet values, same cell types: the kept operator and hierarchy must be right.
  for (size_t i = 0; i < p.type.size(); ++i)
    if (p.type[i] == pp::kCellDirichlet) p.phi[i] = p.phi[i] > 0 ? 700.0 : -300.0;
  std::vector<double> a = p.phi, b = p.phi;
  const auto sa = reused.solve(p.rows, p.cols, p.type.data(), a.data(), {});
  pp::LaplaceSolver fresh(90, 90);
  const auto sb = fresh.solve(p.rows, p.cols, p.type.data(), b.data(), {});
  ASSERT_TRUE(sa.converged);
  ASSERT_TRUE(sb.converged);
  EXPECT_EQ(sa.levels, sb.levels);
  EXPECT_EQ(sa.active_cells, sb.active_cells);
  for (size_t i = 0; i < a.size(); ++i) ASSERT_EQ(a[i], b[i]) << i;  // same operator, same start
}

TEST(Laplace, ChangedObstacleIsNotServedFromTheKeptSetup) {
  Problem p = make_problem(40, 40, 2, 0.0);
  pp::LaplaceSolver solver(40, 40);
  std::vector<double> open_field = p.phi;
  solver.solve(p.rows, p.cols, p.type.data(), open_field.data(), {});
  // Wall off a column with one gap: the field must change and still satisfy the new operator.
  for (int r = 0; r < 36; ++r) p.type[r * 40 + 20] = pp::kCellObstacle;
  std::vector<double> walled = p.phi;
  const auto s = solver.solve(p.rows, p.cols, p.type.data(), walled.data(), {});
  ASSERT_TRUE(s.converged);
  EXPECT_LE(pp::laplace_relative_residual(p.rows, p.cols, p.type.data(), walled.data()), 1e-10);
  double max_change = 0;
  for (size_t i = 0; i < walled.size(); ++i)
    max_change = std::max(max_change, std::fabs(walled[i] - open_field[i]));
  EXPECT_GT(max_change, 10.0);
}

TEST(Laplace, LevelCapStillAgreesWithJacobi) {
  // The local planner caps the hierarchy (max_levels = 1: symmetric Gauss-Seidel PCG).
  Problem a = make_problem(40, 36, 7, 0.12);
  Problem b = a;
  pp::LaplaceSettings st;
  st.tolerance = 1e-9;
  st.max_iterations = 2000000;
  ASSERT_TRUE(pp::solve_jacobi(a.rows, a.cols, a.type.data(), a.phi.data(), st).converged);
  pp::LaplaceSolver solver(40, 40);
  st.max_iterations = 2000;
  st.max_levels = 1;
  st.smoothing_sweeps = 1;
  const auto s = solver.solve(b.rows, b.cols, b.type.data(), b.phi.data(), st);
  ASSERT_TRUE(s.converged);
  EXPECT_EQ(s.levels, 1);
  double max_diff = 0;
  for (size_t i = 0; i < a.phi.size(); ++i)
    max_diff = std::max(max_diff, std::fabs(a.phi[i] - b.phi[i]));
  EXPECT_LT(max_diff, 1e-3);
}

TEST(Laplace, RebuildingTheSetupDoesNotAllocate) {
  Problem p = make_problem(160, 160, 17, 0.1);
  pp::LaplaceSolver solver(160, 160);
  solver.solve(p.rows, p.cols, p.type.data(), p.phi.data(), {});
  p.type[50 * 160 + 50] =
      p.type[50 * 160 + 50] == pp::kCellObstacle ? pp::kCellFree : pp::kCellObstacle;
  polibot::core::AllocationScope scope;
  const auto s = solver.solve(p.rows, p.cols, p.type.data(), p.phi.data(), {});
  EXPECT_EQ(scope.allocations(), 0u);
  EXPECT_TRUE(s.converged);
}

TEST(Laplace, OneCellCorridorOnAnOddRowIsCarriedToTheCoarseLevels) {
  // Row 63 (odd) is a one-cell dead-end corridor along the top border, open to the field only at
  // its east end: every coarse position of the corridor is a wall of row 62, so without adopting
  // its points as coarse points (adopt_orphans) the corridor had no interpolation and the PCG
  // needed 25 iterations (15 with it).
  const int n = 64;
  Problem a{n, n, std::vector<uint8_t>(n * n, pp::kCellFree), std::vector<double>(n * n, 0.0)};
  for (int c = 0; c < n - 6; ++c) a.type[(n - 2) * n + c] = pp::kCellObstacle;
  const int s = (n / 5) * n + n / 5, g = (n / 2) * n + 4 * n / 5;
  a.type[s] = a.type[g] = pp::kCellDirichlet;
  a.phi[s] = 1e3;
  a.phi[g] = -1e3;
  Problem b = a;
  pp::LaplaceSettings st;
  st.tolerance = 1e-10;
  pp::LaplaceSolver solver(n, n);
  const auto sm = solver.solve(b.rows, b.cols, b.type.data(), b.phi.data(), st);
  ASSERT_TRUE(sm.converged);
  EXPECT_LE(sm.iterations, 18);
  st.max_iterations = 2000000;
  ASSERT_TRUE(pp::solve_jacobi(a.rows, a.cols, a.type.data(), a.phi.data(), st).converged);
  double max_diff = 0;
  for (size_t i = 0; i < a.phi.size(); ++i)
    max_diff = std::max(max_diff, std::fabs(a.phi[i] - b.phi[i]));
  EXPECT_LT(max_diff, 1e-3);
}
