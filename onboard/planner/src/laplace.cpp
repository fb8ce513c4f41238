// Multigrid-preconditioned CG for the 9-point Laplacian (see laplace.hpp). The solver is written by
// hand because it must be allocation-free and aware of the obstacle topology: Eigen's sparse
// solvers allocate on every factorization and have no multigrid; coarse operators here come
// from aggregating fine cells (Galerkin P^T A P with piecewise-constant P), which keeps walls
// impermeable on every level.
#include "polibot/planner/laplace.hpp"

#include <algorithm>
#include <cmath>

namespace polibot::planner {
namespace {

// Neighbour k: (dr, dc). 0..3 orthogonal (weight 4), 4..7 diagonal (weight 1), Eq. 3.49.
constexpr int kDr[8] = {0, 0, 1, -1, 1, 1, -1, -1};
constexpr int kDc[8] = {1, -1, 0, 0, 1, -1, 1, -1};
constexpr float kW[8] = {4, 4, 4, 4, 1, 1, 1, 1};
// Over-correction of the piecewise-constant coarse correction: aggregation multigrid under-shoots
// smooth errors by about half; 1.8 cut PCG iterations from 65 to 24 on a 300x300 test grid.
constexpr double kCoarseScale = 1.8;

int dir_index(int dr, int dc) {
  for (int k = 0; k < 8; ++k)
    if (kDr[k] == dr && kDc[k] == dc) return k;
  return -1;
}

inline bool open_cell(int rows, int cols, const uint8_t* type, int r, int c) {
  return r >= 0 && c >= 0 && r < rows && c < cols && type[r * cols + c] != kCellObstacle;
}

// True when cell (r,c) couples to its neighbour k (both open; diagonals need both orthogonal
// cells between them open: no leaking through corners).
inline bool coupled(int rows, int cols, const uint8_t* type, int r, int c, int k) {
  if (!open_cell(rows, cols, type, r + kDr[k], c + kDc[k])) return false;
  if (k < 4) return true;
  return open_cell(rows, cols, type, r + kDr[k], c) && open_cell(rows, cols, type, r, c + kDc[k]);
}

double dot(const std::vector<double>& a, const std::vector<double>& b, size_t n) {
  double s = 0;
  for (size_t i = 0; i < n; ++i) s += a[i] * b[i];
  return s;
}

}  // namespace

LaplaceSolver::LaplaceSolver(int max_rows, int max_cols) : max_rows_(max_rows), max_cols_(max_cols) {
  int r = max_rows, c = max_cols;
  while (true) {
    Level L;
    L.rows = r;
    L.cols = c;
    L.stride = c + 2;
    const size_t n = static_cast<size_t>(r + 2) * (c + 2);
    L.diag.assign(n, 0);
    L.x.assign(n, 0);
    L.b.assign(n, 0);
    L.r.assign(n, 0);
    L.w.assign(n * 8, 0.f);
    if (levels_.empty()) {
      L.fdiag.assign(n, 0.f);
      L.finv.assign(n, 0.f);
      L.irregular.assign(n, 0);
      L.mask.assign(n, 0);
    }
    levels_.push_back(std::move(L));
    if (r <= 1 && c <= 1) break;
    r = (r + 1) / 2;
    c = (c + 1) / 2;
  }
  const size_t n0 = levels_[0].diag.size();
  for (auto* v : {&pb_, &pr_, &pz_, &pp_, &pq_, &px_}) v->assign(n0, 0);
  queue_.assign(static_cast<size_t>(max_rows) * max_cols, 0);
  reached_.assign(static_cast<size_t>(max_rows) * max_cols, 0);
  coarse_a_.setZero(kCoarseMax, kCoarseMax);
  coarse_rhs_.setZero(kCoarseMax);
  coarse_index_.assign(n0, -1);
  open_.assign(n0, 0);
}

bool LaplaceSolver::reached(int r, int c) const {
  return r >= 0 && c >= 0 && c < cur_cols_ && reached_[static_cast<size_t>(r) * cur_cols_ + c];
}

void LaplaceSolver::build_fine(int rows, int cols, const uint8_t* type, const double* phi) {
  Level& L = levels_[0];
  L.rows = rows;
  L.cols = cols;
  L.stride = cols + 2;
  const size_t n = static_cast<size_t>(rows + 2) * L.stride;
  std::fill(L.diag.begin(), L.diag.begin() + n, 0.0);
  std::fill(L.w.begin(), L.w.begin() + n * 8, 0.f);
  std::fill(L.fdiag.begin(), L.fdiag.begin() + n, 0.f);
  std::fill(L.finv.begin(), L.finv.begin() + n, 0.f);
  std::fill(L.irregular.begin(), L.irregular.begin() + n, 0);
  std::fill(L.mask.begin(), L.mask.begin() + n, 0);
  std::fill(pb_.begin(), pb_.begin() + n, 0.0);
  std::fill(px_.begin(), px_.begin() + n, 0.0);
  const size_t cells = static_cast<size_t>(rows) * cols;
  std::fill(reached_.begin(), reached_.begin() + cells, 0);
  cur_cols_ = cols;
  // Padded open-cell flags make the coupling test branch-light (no bounds checks).
  const long S = L.stride;
  const long off[8] = {1, -1, S, -S, S + 1, S - 1, -S + 1, -S - 1};
  const long offr[8] = {0, 0, 0, 0, S, S, -S, -S};  // orthogonal cells beside a diagonal move
  const long offc[8] = {0, 0, 0, 0, 1, -1, 1, -1};
  std::fill(open_.begin(), open_.begin() + n, 0);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) open_[(r + 1) * S + c + 1] = type[r * cols + c] != kCellObstacle;
  auto cpl = [&](long p, int k) {
    return open_[p + off[k]] && (k < 4 || (open_[p + offr[k]] && open_[p + offc[k]]));
  };
  auto cell_of = [&](long p) { return static_cast<int>((p / S - 1) * cols + (p % S - 1)); };
  // Flood fill from the Dirichlet cells through the couplings: only reached cells are unknowns.
  size_t head = 0, tail = 0;
  for (size_t i = 0; i < cells; ++i)
    if (type[i] == kCellDirichlet) {
      reached_[i] = 1;
      queue_[tail++] = static_cast<int32_t>(i);
    }
  while (head < tail) {
    const int i = queue_[head++];
    const long p = static_cast<long>(i / cols + 1) * S + i % cols + 1;
    for (int k = 0; k < 8; ++k) {
      if (!cpl(p, k)) continue;
      const int j = cell_of(p + off[k]);
      if (reached_[j] || type[j] != kCellFree) continue;
      reached_[j] = 1;
      queue_[tail++] = j;
    }
  }
  int active = 0;
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      const int i = r * cols + c;
      if (type[i] != kCellFree || !reached_[i]) continue;
      const long p = static_cast<long>(r + 1) * S + c + 1;
      double d = 0, b = 0;
      uint8_t m = 0;
      for (int k = 0; k < 8; ++k) {
        if (!open_[p + off[k]]) continue;
        const int j = cell_of(p + off[k]);
        if (!cpl(p, k)) {
          // A free neighbour that is not coupled would wrongly enter the constant stencil.
          if (type[j] == kCellFree && reached_[j]) L.irregular[p] = 1;
          continue;
        }
        d += kW[k];
        if (type[j] == kCellDirichlet) {
          b += kW[k] * phi[j];
        } else {
          L.w[p * 8 + k] = kW[k];
          m |= static_cast<uint8_t>(1u << k);
        }
      }
      L.diag[p] = d;
      L.fdiag[p] = static_cast<float>(d);
      L.finv[p] = static_cast<float>(1.0 / d);
      L.mask[p] = m;
      pb_[p] = b;
      px_[p] = std::isfinite(phi[i]) ? phi[i] : 0.0;
      ++active;
    }
  L.active = active;
}

void LaplaceSolver::coarsen(const Level& f, Level& c) {
  c.rows = (f.rows + 1) / 2;
  c.cols = (f.cols + 1) / 2;
  c.stride = c.cols + 2;
  const size_t n = static_cast<size_t>(c.rows + 2) * c.stride;
  std::fill(c.diag.begin(), c.diag.begin() + n, 0.0);
  std::fill(c.w.begin(), c.w.begin() + n * 8, 0.f);
  for (int r = 0; r < f.rows; ++r)
    for (int cc = 0; cc < f.cols; ++cc) {
      const size_t p = static_cast<size_t>(r + 1) * f.stride + cc + 1;
      if (f.diag[p] == 0) continue;
      const int R = r / 2, C = cc / 2;
      const size_t P = static_cast<size_t>(R + 1) * c.stride + C + 1;
      c.diag[P] += f.diag[p];
      for (int k = 0; k < 8; ++k) {
        const float w = f.w[p * 8 + k];
        if (w == 0.f) continue;
        const int R2 = (r + kDr[k]) / 2, C2 = (cc + kDc[k]) / 2;
        if (R2 == R && C2 == C)
          c.diag[P] -= w;
        else
          c.w[P * 8 + dir_index(R2 - R, C2 - C)] += w;
      }
    }
  int active = 0;
  for (size_t i = 0; i < n; ++i) active += c.diag[i] > 0;
  c.active = active;
}

void LaplaceSolver::apply_fine(const Level& L, const std::vector<double>& x,
                               std::vector<double>& y) const {
  const long s = L.stride;
  const long off[8] = {1, -1, s, -s, s + 1, s - 1, -s + 1, -s - 1};
  for (int r = 0; r < L.rows; ++r) {
    long p = (r + 1) * s + 1;
    for (int c = 0; c < L.cols; ++c, ++p) {
      double acc;
      if (L.irregular[p]) {
        acc = 0;
        for (int k = 0; k < 8; ++k)
          if (L.mask[p] & (1u << k)) acc += kW[k] * x[p + off[k]];
      } else {
        acc = 4.0 * (x[p + 1] + x[p - 1] + x[p + s] + x[p - s]) + x[p + s + 1] + x[p + s - 1] +
              x[p - s + 1] + x[p - s - 1];
      }
      y[p] = L.finv[p] > 0 ? L.fdiag[p] * x[p] - acc : 0.0;
    }
  }
}

// Gauss-Seidel in four colours (2x2 pattern): cells of one colour never neighbour each other in
// the 9-point stencil, so each colour sweep has no loop-carried dependence (the lexicographic sweep
// was latency-bound). Forward = colours 0..3, backward = 3..0, so the V-cycle stays symmetric (PCG).
void LaplaceSolver::gs_fine(Level& L, bool forward) const {
  const long s = L.stride;
  const long off[8] = {1, -1, s, -s, s + 1, s - 1, -s + 1, -s - 1};
  double* __restrict x = L.x.data();
  const double* __restrict b = L.b.data();
  const float* __restrict inv = L.finv.data();
  const uint8_t* __restrict irr = L.irregular.data();
  for (int k4 = 0; k4 < 4; ++k4) {
    const int colour = forward ? k4 : 3 - k4;
    const int ry = colour >> 1, cx = colour & 1;
    for (int r = ry; r < L.rows; r += 2) {
      long p = (r + 1) * s + 1 + cx;
      for (int c = cx; c < L.cols; c += 2, p += 2) {
        double acc;
        if (irr[p]) {
          acc = 0;
          for (int k = 0; k < 8; ++k)
            if (L.mask[p] & (1u << k)) acc += kW[k] * x[p + off[k]];
        } else {
          acc = 4.0 * (x[p + 1] + x[p - 1] + x[p + s] + x[p - s]) + x[p + s + 1] + x[p + s - 1] +
                x[p - s + 1] + x[p - s - 1];
        }
        x[p] = (b[p] + acc) * inv[p];  // inactive: inv = 0, b = 0 -> stays 0
      }
    }
  }
}

void LaplaceSolver::apply(const Level& L, const std::vector<double>& x,
                          std::vector<double>& y) const {
  if (&L == &levels_[0]) {
    apply_fine(L, x, y);
    return;
  }
  const int s = L.stride;
  const int off[8] = {1, -1, s, -s, s + 1, s - 1, -s + 1, -s - 1};
  for (int r = 0; r < L.rows; ++r) {
    size_t p = static_cast<size_t>(r + 1) * s + 1;
    for (int c = 0; c < L.cols; ++c, ++p) {
      const double d = L.diag[p];
      if (d == 0) {
        y[p] = 0;
        continue;
      }
      const float* w = &L.w[p * 8];
      double acc = d * x[p];
      for (int k = 0; k < 8; ++k) acc -= w[k] * x[p + off[k]];
      y[p] = acc;
    }
  }
}

void LaplaceSolver::residual(const Level& L, const std::vector<double>& x,
                             std::vector<double>& r) const {
  apply(L, x, r);
  const size_t n = static_cast<size_t>(L.rows + 2) * L.stride;
  for (size_t i = 0; i < n; ++i) r[i] = L.diag[i] > 0 ? L.b[i] - r[i] : 0.0;
}

void LaplaceSolver::gs_sweep(Level& L, bool forward) const {
  if (&L == &levels_[0]) {
    gs_fine(L, forward);
    return;
  }
  const int s = L.stride;
  const int off[8] = {1, -1, s, -s, s + 1, s - 1, -s + 1, -s - 1};
  for (int k4 = 0; k4 < 4; ++k4) {  // four colours, as gs_fine
    const int colour = forward ? k4 : 3 - k4;
    const int ry = colour >> 1, cx = colour & 1;
    for (int r = ry; r < L.rows; r += 2) {
      size_t p = static_cast<size_t>(r + 1) * s + 1 + cx;
      for (int c = cx; c < L.cols; c += 2, p += 2) {
        const double d = L.diag[p];
        if (d == 0) continue;  // inactive
        const float* w = &L.w[p * 8];
        double acc = L.b[p];
        for (int k = 0; k < 8; ++k) acc += w[k] * L.x[p + off[k]];
        L.x[p] = acc / d;
      }
    }
  }
}

void LaplaceSolver::coarse_factor() {
  Level& C = levels_[n_levels_ - 1];
  const size_t n = static_cast<size_t>(C.rows + 2) * C.stride;
  int m = 0;
  for (size_t i = 0; i < n; ++i) coarse_index_[i] = C.diag[i] > 0 ? m++ : -1;
  coarse_n_ = m;
  coarse_a_.topLeftCorner(m, m).setZero();
  const int s = C.stride;
  const int off[8] = {1, -1, s, -s, s + 1, s - 1, -s + 1, -s - 1};
  for (size_t i = 0; i < n; ++i) {
    const int a = coarse_index_[i];
    if (a < 0) continue;
    coarse_a_(a, a) = C.diag[i];
    for (int k = 0; k < 8; ++k) {
      const float w = C.w[i * 8 + k];
      if (w == 0.f) continue;
      const int b = coarse_index_[i + off[k]];
      if (b >= 0) coarse_a_(a, b) = -w;
    }
  }
  // In-place Cholesky (SPD: every active cell is connected to a Dirichlet cell).
  Eigen::Ref<Eigen::MatrixXd> block = coarse_a_.topLeftCorner(m, m);
  Eigen::LLT<Eigen::Ref<Eigen::MatrixXd>> llt(block);
  (void)llt;
}

void LaplaceSolver::coarse_solve() {
  Level& C = levels_[n_levels_ - 1];
  const size_t n = static_cast<size_t>(C.rows + 2) * C.stride;
  const int m = coarse_n_;
  for (size_t i = 0; i < n; ++i)
    if (coarse_index_[i] >= 0) coarse_rhs_(coarse_index_[i]) = C.b[i];
  auto v = coarse_rhs_.head(m);
  auto A = coarse_a_.topLeftCorner(m, m);
  A.triangularView<Eigen::Lower>().solveInPlace(v);
  A.triangularView<Eigen::Lower>().transpose().solveInPlace(v);
  for (size_t i = 0; i < n; ++i) C.x[i] = coarse_index_[i] >= 0 ? coarse_rhs_(coarse_index_[i]) : 0.0;
}

void LaplaceSolver::vcycle(int l) {
  if (l == n_levels_ - 1) {
    coarse_solve();
    return;
  }
  Level& L = levels_[l];
  Level& C = levels_[l + 1];
  const size_t n = static_cast<size_t>(L.rows + 2) * L.stride;
  std::fill(L.x.begin(), L.x.begin() + n, 0.0);
  for (int s = 0; s < sweeps_; ++s) gs_sweep(L, true);
  residual(L, L.x, L.r);
  const size_t nc = static_cast<size_t>(C.rows + 2) * C.stride;
  std::fill(C.b.begin(), C.b.begin() + nc, 0.0);
  for (int r = 0; r < L.rows; ++r)
    for (int c = 0; c < L.cols; ++c) {
      const size_t p = static_cast<size_t>(r + 1) * L.stride + c + 1;
      if (L.diag[p] > 0) C.b[static_cast<size_t>(r / 2 + 1) * C.stride + c / 2 + 1] += L.r[p];
    }
  vcycle(l + 1);
  for (int r = 0; r < L.rows; ++r)
    for (int c = 0; c < L.cols; ++c) {
      const size_t p = static_cast<size_t>(r + 1) * L.stride + c + 1;
      if (L.diag[p] > 0) L.x[p] += kCoarseScale * C.x[static_cast<size_t>(r / 2 + 1) * C.stride + c / 2 + 1];
    }
  for (int s = 0; s < sweeps_; ++s) gs_sweep(L, false);
}

SolveStats LaplaceSolver::solve(int rows, int cols, const uint8_t* type, double* phi,
                                const LaplaceSettings& st) {
  SolveStats out;
  if (rows < 1 || cols < 1 || rows > max_rows_ || cols > max_cols_) return out;
  sweeps_ = std::max(1, st.smoothing_sweeps);
  build_fine(rows, cols, type, phi);
  Level& F = levels_[0];
  out.active_cells = F.active;
  // Hierarchy down to a coarsest level small enough for the dense factorization.
  n_levels_ = 1;
  while (levels_[n_levels_ - 1].active > kCoarseMax && n_levels_ < static_cast<int>(levels_.size())) {
    coarsen(levels_[n_levels_ - 1], levels_[n_levels_]);
    ++n_levels_;
  }
  out.levels = n_levels_;
  const size_t n = static_cast<size_t>(rows + 2) * F.stride;
  if (F.active > 0) {
    coarse_factor();
    const double bnorm = std::sqrt(dot(pb_, pb_, n));
    // r = b - A x
    F.b.swap(pb_);
    residual(F, px_, pr_);
    F.b.swap(pb_);
    double rel = bnorm > 0 ? std::sqrt(dot(pr_, pr_, n)) / bnorm : 0.0;
    int it = 0;
    if (rel > st.tolerance && bnorm > 0) {
      auto precondition = [&]() {  // pz = M^-1 pr
        std::copy(pr_.begin(), pr_.begin() + n, F.b.begin());
        vcycle(0);
        std::copy(F.x.begin(), F.x.begin() + n, pz_.begin());
      };
      precondition();
      std::copy(pz_.begin(), pz_.begin() + n, pp_.begin());
      double rz = dot(pr_, pz_, n);
      for (it = 1; it <= st.max_iterations; ++it) {
        apply(F, pp_, pq_);
        const double pq = dot(pp_, pq_, n);
        if (!(pq > 0)) break;
        const double alpha = rz / pq;
        for (size_t i = 0; i < n; ++i) {
          px_[i] += alpha * pp_[i];
          pr_[i] -= alpha * pq_[i];
        }
        rel = std::sqrt(dot(pr_, pr_, n)) / bnorm;
        if (rel <= st.tolerance) break;
        precondition();
        const double rz_new = dot(pr_, pz_, n);
        const double beta = rz_new / rz;
        rz = rz_new;
        for (size_t i = 0; i < n; ++i) pp_[i] = pz_[i] + beta * pp_[i];
      }
    }
    out.iterations = std::min(it, st.max_iterations);
    out.relative_residual = rel;
    out.converged = rel <= st.tolerance;
  } else {
    out.converged = true;
  }
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      const int i = r * cols + c;
      if (type[i] == kCellDirichlet) continue;
      const size_t p = static_cast<size_t>(r + 1) * F.stride + c + 1;
      phi[i] = F.diag[p] > 0 ? px_[p] : 0.0;
    }
  return out;
}

SolveStats solve_jacobi(int rows, int cols, const uint8_t* type, double* phi,
                        const LaplaceSettings& st) {
  LaplaceSolver s(rows, cols);
  s.build_fine(rows, cols, type, phi);
  auto& F = s.levels_[0];
  F.b = s.pb_;
  const size_t n = static_cast<size_t>(rows + 2) * F.stride;
  std::vector<double> x = s.px_, xn(n, 0.0), r(n, 0.0);
  const double bnorm = std::sqrt(dot(F.b, F.b, n));
  const int st_ = F.stride;
  const int off[8] = {1, -1, st_, -st_, st_ + 1, st_ - 1, -st_ + 1, -st_ - 1};
  SolveStats out;
  out.active_cells = F.active;
  out.levels = 1;
  double rel = 0;
  int it = 0;
  auto relres = [&]() {
    s.residual(F, x, r);
    return bnorm > 0 ? std::sqrt(dot(r, r, n)) / bnorm : 0.0;
  };
  rel = relres();
  while (rel > st.tolerance && it < st.max_iterations) {
    for (int k = 0; k < 16 && it < st.max_iterations; ++k, ++it) {
      // Eq. 3.50: φ^k = (Σ w φ^{k-1}) / Σ w, walls mirrored (they drop out).
      for (size_t p = 0; p < n; ++p) {
        const double d = F.diag[p];
        if (d == 0) continue;
        const float* w = &F.w[p * 8];
        double acc = F.b[p];
        for (int q = 0; q < 8; ++q) acc += w[q] * x[p + off[q]];
        xn[p] = acc / d;
      }
      x.swap(xn);
    }
    rel = relres();
  }
  out.iterations = it;
  out.relative_residual = rel;
  out.converged = rel <= st.tolerance;
  for (int rr = 0; rr < rows; ++rr)
    for (int c = 0; c < cols; ++c) {
      const int i = rr * cols + c;
      if (type[i] == kCellDirichlet) continue;
      const size_t p = static_cast<size_t>(rr + 1) * F.stride + c + 1;
      phi[i] = F.diag[p] > 0 ? x[p] : 0.0;
    }
  return out;
}

double laplace_relative_residual(int rows, int cols, const uint8_t* type, const double* phi) {
  LaplaceSolver s(rows, cols);
  s.build_fine(rows, cols, type, phi);
  auto& F = s.levels_[0];
  F.b = s.pb_;
  const size_t n = static_cast<size_t>(rows + 2) * F.stride;
  std::vector<double> r(n, 0.0);
  s.residual(F, s.px_, r);
  const double bnorm = std::sqrt(dot(F.b, F.b, n));
  return bnorm > 0 ? std::sqrt(dot(r, r, n)) / bnorm : 0.0;
}

}  // namespace polibot::planner
