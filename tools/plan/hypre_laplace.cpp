#include "hypre_laplace.hpp"

#include <HYPRE.h>
#include <HYPRE_IJ_mv.h>
#include <HYPRE_krylov.h>
#include <HYPRE_parcsr_ls.h>
#include <mpi.h>
#include <time.h>

#include <cstdlib>
#include <vector>

#include "polibot/planner/laplace.hpp"

namespace polibot::plan_tool {
namespace {
double thread_ms() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}
constexpr int kDr[8] = {0, 0, 1, -1, 1, 1, -1, -1};
constexpr int kDc[8] = {1, -1, 0, 0, 1, -1, 1, -1};
constexpr double kW[8] = {4, 4, 4, 4, 1, 1, 1, 1};
bool g_init = false;
}  // namespace

void hypre_init(int* argc, char*** argv) {
  if (g_init) return;
  MPI_Init(argc, argv);
  HYPRE_Init();
  g_init = true;
  std::atexit([] {
    HYPRE_Finalize();
    MPI_Finalize();
  });
}

HypreResult hypre_boomeramg_solve(int rows, int cols, const uint8_t* type, double* phi, double tol,
                                  int max_it) {
  namespace pp = polibot::planner;
  HypreResult res;
  const int n = rows * cols;
  auto open = [&](int r, int c) {
    return r >= 0 && c >= 0 && r < rows && c < cols && type[r * cols + c] != pp::kCellObstacle;
  };
  auto coupled = [&](int r, int c, int k) {
    const int rr = r + kDr[k], cc = c + kDc[k];
    return open(rr, cc) && (k < 4 || (open(rr, c) && open(r, cc)));
  };
  // Unknowns: free cells reached from a Dirichlet cell through the couplings.
  std::vector<int> id(n, -1), stack;
  std::vector<uint8_t> seen(n, 0);
  for (int i = 0; i < n; ++i)
    if (type[i] == pp::kCellDirichlet) {
      seen[i] = 1;
      stack.push_back(i);
    }
  int m = 0;
  while (!stack.empty()) {
    const int i = stack.back();
    stack.pop_back();
    const int r = i / cols, c = i % cols;
    for (int k = 0; k < 8; ++k) {
      if (!coupled(r, c, k)) continue;
      const int j = (r + kDr[k]) * cols + c + kDc[k];
      if (seen[j]) continue;
      seen[j] = 1;
      if (type[j] == pp::kCellFree) id[j] = m++;
      stack.push_back(j);
    }
  }
  res.unknowns = m;
  for (int i = 0; i < n; ++i)
    if (type[i] != pp::kCellDirichlet) phi[i] = 0.0;
  if (m == 0) {
    res.ok = true;
    return res;
  }
  const double t0 = thread_ms();
  HYPRE_IJMatrix A;
  HYPRE_IJVector b, x;
  HYPRE_IJMatrixCreate(MPI_COMM_WORLD, 0, m - 1, 0, m - 1, &A);
  HYPRE_IJMatrixSetObjectType(A, HYPRE_PARCSR);
  std::vector<HYPRE_Int> sizes(m, 0);
  for (int i = 0; i < n; ++i)
    if (id[i] >= 0) {
      int cnt = 1;
      for (int k = 0; k < 8; ++k)
        if (coupled(i / cols, i % cols, k) &&
            id[(i / cols + kDr[k]) * cols + i % cols + kDc[k]] >= 0)
          ++cnt;
      sizes[id[i]] = cnt;
    }
  HYPRE_IJMatrixSetRowSizes(A, sizes.data());
  HYPRE_IJMatrixInitialize(A);
  HYPRE_IJVectorCreate(MPI_COMM_WORLD, 0, m - 1, &b);
  HYPRE_IJVectorSetObjectType(b, HYPRE_PARCSR);
  HYPRE_IJVectorInitialize(b);
  HYPRE_IJVectorCreate(MPI_COMM_WORLD, 0, m - 1, &x);
  HYPRE_IJVectorSetObjectType(x, HYPRE_PARCSR);
  HYPRE_IJVectorInitialize(x);
  std::vector<HYPRE_BigInt> cols_idx(9);
  std::vector<double> vals(9);
  for (int i = 0; i < n; ++i) {
    if (id[i] < 0) continue;
    const int r = i / cols, c = i % cols;
    double diag = 0, rhs = 0;
    HYPRE_Int nnz = 1;
    HYPRE_BigInt row = id[i];
    cols_idx[0] = row;
    for (int k = 0; k < 8; ++k) {
      if (!coupled(r, c, k)) continue;
      const int j = (r + kDr[k]) * cols + c + kDc[k];
      diag += kW[k];
      if (type[j] == pp::kCellDirichlet) {
        rhs += kW[k] * phi[j];
      } else if (id[j] >= 0) {
        cols_idx[nnz] = id[j];
        vals[nnz] = -kW[k];
        ++nnz;
      }
    }
    vals[0] = diag;
    HYPRE_IJMatrixSetValues(A, 1, &nnz, &row, cols_idx.data(), vals.data());
    double zero = 0;
    HYPRE_IJVectorSetValues(b, 1, &row, &rhs);
    HYPRE_IJVectorSetValues(x, 1, &row, &zero);
  }
  HYPRE_IJMatrixAssemble(A);
  HYPRE_IJVectorAssemble(b);
  HYPRE_IJVectorAssemble(x);
  HYPRE_ParCSRMatrix pA;
  HYPRE_ParVector pb, px;
  HYPRE_IJMatrixGetObject(A, reinterpret_cast<void**>(&pA));
  HYPRE_IJVectorGetObject(b, reinterpret_cast<void**>(&pb));
  HYPRE_IJVectorGetObject(x, reinterpret_cast<void**>(&px));
  HYPRE_Solver pcg, amg;
  HYPRE_ParCSRPCGCreate(MPI_COMM_WORLD, &pcg);
  HYPRE_PCGSetTol(pcg, tol);
  HYPRE_PCGSetMaxIter(pcg, max_it);
  HYPRE_PCGSetTwoNorm(pcg, 1);  // ||r||2 / ||b||2, the criterion of LaplaceSolver
  HYPRE_PCGSetLogging(pcg, 1);
  HYPRE_BoomerAMGCreate(&amg);
  // Usual 2-D settings: HMIS coarsening, ext+i interpolation, symmetric hybrid Gauss-Seidel, one
  // V(1,1) cycle per PCG iteration.
  HYPRE_BoomerAMGSetCoarsenType(amg, 10);
  HYPRE_BoomerAMGSetInterpType(amg, 6);
  HYPRE_BoomerAMGSetPMaxElmts(amg, 4);
  HYPRE_BoomerAMGSetStrongThreshold(amg, 0.25);
  HYPRE_BoomerAMGSetRelaxType(amg, 6);
  HYPRE_BoomerAMGSetNumSweeps(amg, 1);
  HYPRE_BoomerAMGSetTol(amg, 0.0);
  HYPRE_BoomerAMGSetMaxIter(amg, 1);
  HYPRE_BoomerAMGSetPrintLevel(amg, 0);
  HYPRE_PCGSetPrecond(pcg, reinterpret_cast<HYPRE_PtrToSolverFcn>(HYPRE_BoomerAMGSolve),
                      reinterpret_cast<HYPRE_PtrToSolverFcn>(HYPRE_BoomerAMGSetup), amg);
  HYPRE_ParCSRPCGSetup(pcg, pA, pb, px);
  const double t1 = thread_ms();
  HYPRE_ParCSRPCGSolve(pcg, pA, pb, px);
  const double t2 = thread_ms();
  HYPRE_Int its = 0;
  double rel = 0;
  HYPRE_PCGGetNumIterations(pcg, &its);
  HYPRE_PCGGetFinalRelativeResidualNorm(pcg, &rel);
  res.iterations = its;
  res.relative_residual = rel;
  res.setup_ms = t1 - t0;
  res.solve_ms = t2 - t1;
  res.ok = rel <= tol;
  std::vector<HYPRE_BigInt> idx(m);
  std::vector<double> sol(m);
  for (int k = 0; k < m; ++k) idx[k] = k;
  HYPRE_IJVectorGetValues(x, m, idx.data(), sol.data());
  for (int i = 0; i < n; ++i)
    if (id[i] >= 0) phi[i] = sol[id[i]];
  HYPRE_BoomerAMGDestroy(amg);
  HYPRE_ParCSRPCGDestroy(pcg);
  HYPRE_IJMatrixDestroy(A);
  HYPRE_IJVectorDestroy(b);
  HYPRE_IJVectorDestroy(x);
  return res;
}

}  // namespace polibot::plan_tool
