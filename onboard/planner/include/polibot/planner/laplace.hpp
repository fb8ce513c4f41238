#pragma once
// Laplace's equation on the planning grid (thesis §3.3.2), library polibot_planner.
//
// Discretization: the 9-point stencil of Eq. 3.49 (weights 4 orthogonal, 1 diagonal, centre 20).
// Dirichlet cells (start +1e3, goal -1e3, Eqs. 3.51-3.52, or any prescribed value) are fixed.
// Zero-flux Neumann walls (Eq. 3.53) at obstacles and the grid border are the two-point mirror
// φ_wall = φ_centre, i.e. a wall neighbour drops out of the stencil and the centre weight shrinks
// accordingly. A diagonal neighbour is coupled only when both orthogonal cells between them are
// open, so potential never leaks through an obstacle corner. This is a symmetric positive definite
// graph Laplacian on the free cells connected to a Dirichlet cell; free cells that no Dirichlet
// cell reaches (e.g. inside a closed crater) are left out and get φ = 0 (they are unreachable
// anyway).
//
// Solvers, all in double precision:
//  - solve_jacobi(): the thesis's plain Jacobi iteration (Eq. 3.50), the reference.
//  - LaplaceSolver: conjugate gradients preconditioned by a geometric "black-box" multigrid
//    V(ν,ν) cycle (Dendy 1982): standard 2:1 coarsening of the grid points, operator-dependent
//    interpolation (the weights are built from the stencil itself, so a wall neighbour, which has
//    no coupling, contributes nothing: no interpolation through obstacles or obstacle corners),
//    Galerkin coarse operators R A P with R = Pᵀ (again 9-point stencils, walls stay impermeable on
//    every level), four-colour Gauss-Seidel smoothing (forward before, backward after the coarse
//    correction, so the preconditioner is symmetric) and dense Cholesky on the coarsest level. The
//    coarse levels fix exactly the smooth error components that make plain relaxation stall far
//    from the endpoints, where the potential is nearly flat (the vanishing-gradient problem). The
//    stop criterion is the relative residual ||b - A φ||2 / ||b||2, the same for every solver.
//    A 2:1 coarse grid alone cannot represent a narrow corridor that lies between its coarse
//    positions (a one-cell strip along an odd row of some level, e.g. along the map border or
//    between a crater rim and a rock field): such "orphan" points would get no interpolation, and
//    an error smooth along the corridor decayed by relaxation only (21 PCG iterations on the 680²
//    Mars map). Where the coarse point of an orphan's 2x2 block has no fine point of its own (a
//    wall), the orphan becomes that coarse point (adopt_orphans), which carries the corridor to
//    the next level: 10 iterations on the same map.
//    When the cell types equal those of the previous solve (the local planner between terrain
//    updates), the operator, the hierarchy and the coarse factorization are reused and only the
//    Dirichlet values and the warm start are read again.
// The solver owns all its memory, sized at construction for max_rows x max_cols: solve() does no
// heap allocation (it is used in the 10 Hz local cycle).
#include <Eigen/Dense>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace polibot::planner {

constexpr uint8_t kCellFree = 0;
constexpr uint8_t kCellObstacle = 1;
constexpr uint8_t kCellDirichlet = 2;

// Optional progress report for long runs (issue 13 item 5: a plan on a multi-million-cell DTM
// prints progress once it takes more than a second). A plain function pointer and a user pointer,
// so a caller in the real-time path pays nothing and nothing allocates; fn == nullptr = none.
// phase: a static text ("multigrid setup", "PCG", "sparse Cholesky", the planner's phases);
// step / of: how far within the phase (PCG: iteration / max_iterations; of = 0 when unknown);
// value: the phase's figure (PCG: the relative residual; else 0). Called from the solving thread.
struct ProgressHook {
  void (*fn)(void* user, const char* phase, int step, int of, double value) = nullptr;
  void* user = nullptr;
  void operator()(const char* phase, int step, int of, double value) const {
    if (fn) fn(user, phase, step, of, value);
  }
};

struct LaplaceSettings {
  double tolerance = 1e-10;  // relative residual
  int max_iterations = 400;  // PCG iterations (or Jacobi sweeps for solve_jacobi)
  int smoothing_sweeps = 2;  // Gauss-Seidel sweeps before and after each coarse correction
  // Most multigrid levels (0 = down to a coarsest level small enough for the dense factorization).
  // With a cap the last level is smoothed instead of solved: cheaper setup for small, warm-started
  // problems with a Dirichlet border (the local window), where the operator is well conditioned.
  int max_levels = 0;
  // Work bound in work units (WU: one 9-point Jacobi sweep over the fine grid); 0 = none. The
  // solver counts its own cost analytically (fine matrix-vector product 1 WU, each Gauss-Seidel
  // sweep, residual and transfer in proportion to the level's cells); the benchmark measures the
  // real ratio solve_ms / sweep_ms. PCG stops before an iteration that would exceed the bound.
  double max_work_units = 0;
  // Sparse direct fallback (issue 20): when PCG does not reach the tolerance within the bound (or
  // its convergence rate over the last 4 iterations, checked every 8, predicts it will not), and
  // the problem has at most this many unknowns, the solve finishes with a sparse Cholesky
  // factorization (Eigen SimplicialLDLT, AMD ordering) of the same operator. That is exact on any
  // topology (dense random fields near the percolation threshold, where the geometric coarsening
  // stalls) but allocates (~12 bytes per fill entry; a 50 k-cell percolation backbone needs ~1.5 M
  // entries). 0 = never (the default: the 10 Hz local cycle must not allocate).
  int direct_max_cells = 0;
  ProgressHook progress;  // setup, every PCG iteration, the direct fallback (none by default)
};

enum class SolveMethod { kMultigridPcg = 0, kSparseCholesky };
const char* solve_method_name(SolveMethod m);

struct SolveStats {
  int iterations = 0;
  double relative_residual = 0.0;
  bool converged = false;
  int active_cells = 0;  // free cells connected to a Dirichlet cell
  int levels = 0;        // multigrid levels used
  double work_units =
      0;  // the solver's own count of its cost (see LaplaceSettings::max_work_units)
  bool budget_exhausted = false;  // stopped by max_work_units (or max_iterations) before tolerance
  SolveMethod method = SolveMethod::kMultigridPcg;  // what produced the returned field
  long direct_factor_nonzeros = 0;                  // nnz(L) when the sparse Cholesky ran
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
  bool reached(int r, int c) const {
    return r >= 0 && c >= 0 && c < cur_cols_ && r < last_rows_ &&
           reached_[static_cast<size_t>(r) * cur_cols_ + c];
  }
  // Forget the setup kept from the last solve (the next solve rebuilds it; for benchmarks).
  void invalidate_setup() { setup_valid_ = false; }

 private:
  friend class JacobiReference;
  friend SolveStats solve_jacobi(int, int, const uint8_t*, double*, const LaplaceSettings&);
  friend double laplace_relative_residual(int, int, const uint8_t*, const double*);
  // One grid level, padded by one ring of inactive cells (stride = cols + 2). Inactive cells
  // (obstacles, Dirichlet cells, unreached cells, padding) have diag = inv = 0 and x = 0.
  struct Level {
    int rows = 0, cols = 0, stride = 0;
    int active = 0;
    std::vector<double> diag, inv, x, b, r;
    // Coarse levels: the symmetric 9-point Galerkin stencil, stored once per pair of neighbours:
    // w[0..3][p] = -A(p, p + off) for the E, N, NE, NW neighbours (W, S, SW, SE are read at the
    // neighbour). Double: with two Dirichlet cells the operator is nearly singular, and rounded
    // couplings could make a coarse operator indefinite.
    std::vector<double> w[4];
    // Interpolation from the next coarser level to this one: pw[q][p] is the weight of coarse point
    // (r/2 + (q >> 1), c/2 + (q & 1)) at this level's point (r, c).
    std::vector<float> pw[4];
  };
  // solve() phases: setup (kept while the cell types are unchanged), then PCG on the fine level
  // with the multigrid V-cycle as preconditioner, then the optional sparse Cholesky fallback.
  bool setup_reusable(int rows, int cols, const uint8_t* type, const LaplaceSettings& st) const;
  void build_setup(int rows, int cols, const uint8_t* type, const double* phi,
                   const LaplaceSettings& st);
  double pcg_work_per_iteration(size_t n) const;
  void solve_active(size_t n, double wu_iter, const LaplaceSettings& st, SolveStats* out);
  // Returns the iteration count; *rel_out gets the last relative residual.
  int pcg(size_t n, double bnorm, double rel0, double wu_iter, bool direct_ok,
          const LaplaceSettings& st, double* rel_out, double* work_units);
  void precondition();  // pz = M^-1 pr
  // The convergence rate over the last `span` iterations (from rel_then to rel) predicts that the
  // bound (max_work_units or max_iterations) would be exceeded.
  bool pcg_hopeless(int it, double rel, double rel_then, int span, double wu_iter,
                    const LaplaceSettings& st) const;
  void build_fine(int rows, int cols, const uint8_t* type, const double* phi);
  void dirichlet_rhs(const uint8_t* type, const double* phi);
  // Writes the padded fine-level solution x back to phi (row-major, rows x cols): Dirichlet cells
  // keep their value, cells outside the active set get 0.
  void copy_solution(int rows, int cols, const uint8_t* type, const double* x, double* phi) const;
  void interpolation(int l);
  void four_parent_weights(int l);
  bool adopt_orphans(int l);
  struct GalerkinTables;
  void galerkin(int l);
  void coarse_factor();
  // Sparse Cholesky of the fine operator on the active cells into px_; false if it failed.
  // Adds its own work estimate (factorization flops / flops of one sweep) to *wu.
  bool direct_solve(double* wu, long* nnz, double* rel);
  void coarse_solve();
  void vcycle(int l);
  void smooth(int l, bool forward);
  void row_smooth(int l, int r, int cx);
  void residual(int l);  // L.r = L.b - A L.x
  void restrict_residual(int l);
  void prolong_add(int l);
  // Fine level operator: y = A x (0 at inactive cells); returns x · y.
  double apply_fine(const double* x, double* y) const;
  double fine_residual(const double* x, const double* b, double* r) const;  // returns r · r
  double fine_coef(long p, int k) const;
  double level_coef(int l, long p, int k) const;
  void level_coefs(int l, long p, double* a) const;  // a[k] = level_coef(l, p, k), k = 0..7

  int max_rows_, max_cols_;
  std::vector<Level> levels_;
  int n_levels_ = 0;
  std::vector<int32_t> queue_;
  std::vector<uint8_t> open_;  // padded: 1 = in bounds and not an obstacle
  std::vector<uint8_t> reached_;
  std::vector<uint8_t> kind_;  // padded cell kind during build_fine
  // interpolation(): per coarse point (padded index of the next level), the padded index of the
  // orphan fine point adopted as that coarse point, 0 = none (see adopt_orphans).
  std::vector<int32_t> adopted_;
  // Finest level: the constant 9-point stencil (Eq. 3.49) with x = 0 at inactive cells is exact for
  // every "regular" cell; the few irregular ones (a free neighbour cut off by an obstacle corner)
  // are recomputed from their coupling mask in a second pass (cells of one colour never neighbour
  // each other, so the fix-up is exact inside a Gauss-Seidel colour sweep).
  std::vector<uint8_t> mask_;       // bit k: coupled to neighbour k (an unknown)
  std::vector<uint8_t> dmask_;      // bit k: coupled to neighbour k (a Dirichlet cell)
  std::vector<int32_t> irregular_;  // padded indices of irregular cells, by row and column parity
  std::vector<int32_t> irr_row_;    // irregular_[irr_row_[2 r + parity] ..] of that row and parity
  std::vector<double> pb_, pr_, pz_, pp_, pq_, px_;  // PCG vectors on the fine level (padded)
  // Setup reuse: the types of the last solve.
  std::vector<uint8_t> last_type_;
  int last_rows_ = -1, last_cols_ = -1;
  bool setup_valid_ = false;
  int last_max_levels_ = 0;
  double bnorm2_ = 0;  // ||b||² of the fine level (dirichlet_rhs)
  bool coarse_dense_ = true;
  // Coarsest level: dense Cholesky.
  static constexpr int kCoarseMax = 64;
  Eigen::MatrixXd coarse_a_;
  Eigen::VectorXd coarse_rhs_;
  std::vector<int32_t> coarse_index_;  // padded cell -> dense index or -1
  int coarse_n_ = 0;
  int cur_cols_ = 0;
  int sweeps_ = 2;
};

// The thesis's plain Jacobi iteration (Eq. 3.50) on the same operator as a stepping object: the
// benchmark times single sweeps with it (the work unit of issue 13: one 9-point sweep over the
// grid). Allocates at construction (reference use only).
class JacobiReference {
 public:
  // type / phi as for LaplaceSolver::solve (phi: Dirichlet values and the warm start).
  JacobiReference(int rows, int cols, const uint8_t* type, const double* phi);
  ~JacobiReference();
  void sweeps(int k);                     // k Jacobi sweeps
  double relative_residual() const;       // ||b - A φ|| / ||b||
  void copy_solution(double* phi) const;  // rows*cols, as LaplaceSolver::solve writes it
  int active_cells() const;

 private:
  int rows_, cols_;
  std::vector<uint8_t> type_;
  std::unique_ptr<LaplaceSolver> s_;
  std::vector<double> b_, x_, xn_;
  mutable std::vector<double> r_;
  std::vector<float> w_;
  double bnorm_ = 0;
};

// Plain Jacobi (Eq. 3.50) on the same operator, from the phi given (warm start), until the relative
// residual is <= tolerance or max_iterations sweeps. Allocates (reference use only).
SolveStats solve_jacobi(int rows, int cols, const uint8_t* type, double* phi,
                        const LaplaceSettings& settings);

// Relative residual ||b - A φ|| / ||b|| of a field on the operator above (for tests/benchmarks).
double laplace_relative_residual(int rows, int cols, const uint8_t* type, const double* phi);

}  // namespace polibot::planner
