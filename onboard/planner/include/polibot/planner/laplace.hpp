#pragma once
// Laplace's equation on the planning grid (thesis §3.3.2), library polibot_planner.
//
// Discretization: the 9-point stencil of Eq. 3.49 (weights 4 orthogonal, 1 diagonal, centre 20).
// Dirichlet cells (start +1e3, goal -1e3, Eqs. 3.51-3.52, or any prescribed value) are fixed.
// Zero-flux Neumann walls (Eq. 3.53) at obstacles and the grid border are the two-point mirror
// φ_wall = φ_centre, i.e. a wall neighbour drops out of the stencil and the centre weight shrinks
// accordingly. A diagonal neighbour is coupled only when both orthogonal cells between them are
// open, so potential never leaks through an obstacle corner. This is a symmetric positive definite
// graph Laplacian on the free cells connected to a Dirichlet cell; free cells that no Dirichlet cell
// reaches (e.g. inside a closed crater) are left out and get φ = 0 (they are unreachable anyway).
//
// Solvers, all in double precision:
//  - solve_jacobi(): the thesis's plain Jacobi iteration (Eq. 3.50), the reference.
//  - LaplaceSolver: conjugate gradients preconditioned by an aggregation multigrid V-cycle
//    (2x2 aggregation, Galerkin coarse operators, symmetric Gauss-Seidel smoothing, dense Cholesky
//    on the coarsest level). Its coarse levels also act as the coarse-to-fine pyramid: far from the
//    endpoints the potential is nearly flat, and the coarse corrections fix exactly those smooth
//    error components that make plain relaxation stall (the vanishing-gradient problem). The stop
//    criterion is the relative residual ||b - A φ||2 / ||b||2, the same for every solver.
// The solver owns all its memory, sized at construction for max_rows x max_cols: solve() does no
// heap allocation (it is used in the 10 Hz local cycle).
#include <Eigen/Dense>
#include <cstdint>
#include <vector>

namespace polibot::planner {

constexpr uint8_t kCellFree = 0;
constexpr uint8_t kCellObstacle = 1;
constexpr uint8_t kCellDirichlet = 2;

struct LaplaceSettings {
  double tolerance = 1e-10;  // relative residual
  int max_iterations = 400;  // PCG iterations (or Jacobi sweeps for solve_jacobi)
  int smoothing_sweeps = 1;  // Gauss-Seidel sweeps before and after each coarse correction
};

struct SolveStats {
  int iterations = 0;
  double relative_residual = 0.0;
  bool converged = false;
  int active_cells = 0;      // free cells connected to a Dirichlet cell
  int levels = 0;            // multigrid levels used
};

struct LaplaceSettings;
struct SolveStats;
SolveStats solve_jacobi(int rows, int cols, const uint8_t* type, double* phi,
                        const LaplaceSettings& settings);
double laplace_relative_residual(int rows, int cols, const uint8_t* type, const double* phi);

class LaplaceSolver {
 public:
  LaplaceSolver(int max_rows, int max_cols);
  // type: rows*cols kCell* values, row-major. phi: rows*cols; on entry the Dirichlet values and a
  // warm start for free cells (anything finite), on exit the solution (0 at obstacles and at free
  // cells no Dirichlet cell reaches). rows/cols must not exceed the constructor's limits (returns
  // converged=false and leaves phi alone otherwise). No heap allocation.
  SolveStats solve(int rows, int cols, const uint8_t* type, double* phi,
                   const LaplaceSettings& settings);
  // 1 where the last solve() reached the cell from a Dirichlet cell (row-major rows*cols).
  bool reached(int r, int c) const;

 private:
  friend SolveStats solve_jacobi(int, int, const uint8_t*, double*, const LaplaceSettings&);
  friend double laplace_relative_residual(int, int, const uint8_t*, const double*);
  struct Level {
    int rows = 0, cols = 0, stride = 0;
    std::vector<double> diag, x, b, r;
    std::vector<float> w;  // 8 per padded cell
    int active = 0;
    // Finest level only: the constant 9-point stencil with x = 0 at inactive cells gives the exact
    // coupled sum for every "regular" cell, so most cells need no weights (2 B instead of 32 B of
    // memory traffic per cell). Irregular cells (a diagonal neighbour cut off by an obstacle corner)
    // use their coupling mask.
    std::vector<float> fdiag, finv;  // diagonal, 1/diagonal (0 at inactive cells)
    std::vector<uint8_t> irregular, mask;
  };
  void apply_fine(const Level& L, const std::vector<double>& x, std::vector<double>& y) const;
  void gs_fine(Level& L, bool forward) const;
  void build_fine(int rows, int cols, const uint8_t* type, const double* phi);
  void coarsen(const Level& f, Level& c);
  void vcycle(int l);
  void residual(const Level& L, const std::vector<double>& x, std::vector<double>& r) const;
  void apply(const Level& L, const std::vector<double>& x, std::vector<double>& y) const;
  void gs_sweep(Level& L, bool forward) const;
  void coarse_factor();
  void coarse_solve();

  int max_rows_, max_cols_;
  std::vector<Level> levels_;
  int n_levels_ = 0;
  std::vector<int32_t> queue_;
  std::vector<uint8_t> open_;  // padded: 1 = in bounds and not an obstacle
  std::vector<uint8_t> reached_;
  std::vector<double> pb_, pr_, pz_, pp_, pq_, px_;  // PCG vectors on the fine level (padded)
  // Coarsest level: dense Cholesky.
  static constexpr int kCoarseMax = 64;
  Eigen::MatrixXd coarse_a_;
  Eigen::VectorXd coarse_rhs_;
  std::vector<int32_t> coarse_index_;  // padded cell -> dense index or -1
  int coarse_n_ = 0;
  int cur_cols_ = 0;
  int sweeps_ = 1;
};

// Plain Jacobi (Eq. 3.50) on the same operator, from the phi given (warm start), until the relative
// residual is <= tolerance or max_iterations sweeps. Allocates (reference use only).
SolveStats solve_jacobi(int rows, int cols, const uint8_t* type, double* phi,
                        const LaplaceSettings& settings);

// Relative residual ||b - A φ|| / ||b|| of a field on the operator above (for tests/benchmarks).
double laplace_relative_residual(int rows, int cols, const uint8_t* type, const double* phi);

}  // namespace polibot::planner
