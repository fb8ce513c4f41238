#pragma once
// hypre BoomerAMG (as the preconditioner of hypre's PCG) on the planner's 9-point Laplace problem,
// for the side-by-side comparison in polibot-bench-planner (issue 13). Not used onboard: the
// Debian hypre is built with MPI (one more runtime dependency for the product) and it allocates
// per setup. The operator is rebuilt here from the cell types exactly as laplace.hpp states it
// (couplings 4 / 1, no coupling through obstacle corners, Neumann walls drop out, unknowns = free
// cells reached from a Dirichlet cell); the benchmark checks max |Δφ| against LaplaceSolver.
#include <cstdint>

namespace polibot::plan_tool {

struct HypreResult {
  bool ok = false;
  int iterations = 0;
  double relative_residual = 0;       // hypre's final ||r||2 / ||b||2
  double setup_ms = 0, solve_ms = 0;  // thread CPU time
  int unknowns = 0;
};

// MPI_Init once per process (idempotent); MPI_Finalize at exit.
void hypre_init(int* argc, char*** argv);
// Solves to tolerance (relative residual); phi: Dirichlet values in, solution out (0 at obstacles
// and unreached cells), like LaplaceSolver::solve.
HypreResult hypre_boomeramg_solve(int rows, int cols, const uint8_t* type, double* phi,
                                  double tolerance, int max_iterations);

}  // namespace polibot::plan_tool
