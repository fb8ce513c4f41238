// Black-box geometric multigrid as the PCG preconditioner for the 9-point Laplacian (see
// laplace.hpp). Written by hand because it must be allocation-free per solve and aware of the
// obstacle topology: Eigen's sparse solvers allocate on every factorization and have no multigrid.
// Reference for the interpolation: J. E. Dendy, "Black box multigrid", J. Comput. Phys. 48 (1982).
#include "polibot/planner/laplace.hpp"

#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <cmath>
#include <cstring>

namespace polibot::planner {
namespace {

// Neighbour k: (dr, dc). 0..3 orthogonal (weight 4), 4..7 diagonal (weight 1), Eq. 3.49.
// 0 E, 1 W, 2 N, 3 S, 4 NE, 5 NW, 6 SE, 7 SW (N = +row).
constexpr int kDr[8] = {0, 0, 1, -1, 1, 1, -1, -1};
constexpr int kDc[8] = {1, -1, 0, 0, 1, -1, 1, -1};
constexpr double kW[8] = {4, 4, 4, 4, 1, 1, 1, 1};
// Coarse stencils store E, N, NE, NW (index 0..3) at the cell itself; W, S, SW, SE are the E, N,
// NE, NW entries of the neighbour in that direction.

double dot(const double* a, const double* b, size_t n) {
  double s = 0;
  for (size_t i = 0; i < n; ++i) s += a[i] * b[i];
  return s;
}

inline size_t padded_size(int rows, int cols) { return static_cast<size_t>(rows + 2) * (cols + 2); }

}  // namespace

LaplaceSolver::LaplaceSolver(int max_rows, int max_cols)
    : max_rows_(max_rows), max_cols_(max_cols) {
  int r = max_rows, c = max_cols;
  while (true) {
    Level L;
    L.rows = r;
    L.cols = c;
    L.stride = c + 2;
    const size_t n = padded_size(r, c);
    for (auto* v : {&L.diag, &L.inv, &L.x, &L.b, &L.r}) v->assign(n, 0.0);
    if (!levels_.empty())
      for (auto& w : L.w) w.assign(n, 0.0);
    for (auto& pw : L.pw) pw.assign(n, 0.f);
    levels_.push_back(std::move(L));
    if (r <= 1 && c <= 1) break;
    r = (r + 1) / 2;
    c = (c + 1) / 2;
  }
  const size_t n0 = levels_[0].diag.size();
  for (auto* v : {&pb_, &pr_, &pz_, &pp_, &pq_, &px_}) v->assign(n0, 0);
  const size_t cells = static_cast<size_t>(max_rows) * max_cols;
  queue_.assign(n0, 0);
  reached_.assign(cells, 0);
  last_type_.assign(cells, 0);
  irregular_.assign(cells, 0);
  mask_.assign(n0, 0);
  irr_row_.assign(2 * static_cast<size_t>(max_rows) + 1, 0);
  dmask_.assign(n0, 0);
  open_.assign(n0, 0);
  kind_.assign(n0, 0);
  adopted_.assign(n0, 0);
  coarse_a_.setZero(kCoarseMax, kCoarseMax);
  coarse_rhs_.setZero(kCoarseMax);
  coarse_index_.assign(n0, -1);
}

double LaplaceSolver::fine_coef(long p, int k) const { return (mask_[p] >> k) & 1u ? kW[k] : 0.0; }

// -A(p, p + off[k]) on level l: the fine level from its connectivity mask, coarse levels from the
// symmetric storage (one value per neighbour pair, W/S/SW/SE read at the neighbour).
double LaplaceSolver::level_coef(int l, long p, int k) const {
  if (l == 0) return fine_coef(p, k);
  const Level& L = levels_[l];
  const long S = L.stride;
  switch (k) {
    case 0:
      return L.w[0][p];
    case 1:
      return L.w[0][p - 1];
    case 2:
      return L.w[1][p];
    case 3:
      return L.w[1][p - S];
    case 4:
      return L.w[2][p];
    case 5:
      return L.w[3][p];
    case 6:
      return L.w[3][p - S + 1];
    default:
      return L.w[2][p - S - 1];
  }
}

// All eight couplings -A(p, p + off[k]) of a cell (level_coef for k = 0..7, without the switch).
void LaplaceSolver::level_coefs(int l, long p, double* a) const {
  if (l == 0) {
    const unsigned m = mask_[p];
    for (int k = 0; k < 8; ++k) a[k] = (m >> k) & 1u ? kW[k] : 0.0;
    return;
  }
  const Level& L = levels_[l];
  const long S = L.stride;
  a[0] = L.w[0][p];
  a[1] = L.w[0][p - 1];
  a[2] = L.w[1][p];
  a[3] = L.w[1][p - S];
  a[4] = L.w[2][p];
  a[5] = L.w[3][p];
  a[6] = L.w[3][p - S + 1];
  a[7] = L.w[2][p - S - 1];
}

void LaplaceSolver::build_fine(int rows, int cols, const uint8_t* type, const double* phi) {
  Level& L = levels_[0];
  L.rows = rows;
  L.cols = cols;
  L.stride = cols + 2;
  const size_t n = padded_size(rows, cols);
  std::fill_n(L.diag.begin(), n, 0.0);
  std::fill_n(L.inv.begin(), n, 0.0);
  std::fill_n(mask_.begin(), n, 0);
  std::fill_n(dmask_.begin(), n, 0);
  cur_cols_ = cols;
  // Padded open-cell flags make the coupling test branch-light (no bounds checks).
  const long S = L.stride;
  const long off[8] = {1, -1, S, -S, S + 1, S - 1, -S + 1, -S - 1};
  const long offr[8] = {0, 0, 0, 0, S, S, -S, -S};  // orthogonal cells beside a diagonal move
  const long offc[8] = {0, 0, 0, 0, 1, -1, 1, -1};
  std::fill_n(open_.begin(), n, 0);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) open_[(r + 1) * S + c + 1] = type[r * cols + c] != kCellObstacle;
  // Coupled: both open; a diagonal also needs both orthogonal cells between them open (no leaking
  // through obstacle corners).
  auto cpl = [&](long p, int k) {
    return open_[p + off[k]] && (k < 4 || (open_[p + offr[k]] && open_[p + offc[k]]));
  };
  // Flood fill from the Dirichlet cells through the couplings: only reached cells are unknowns.
  // Works on padded indices (no divisions); kind_: 0 wall/padding, 1 free, 2 Dirichlet, |4 reached.
  uint8_t* kind = kind_.data();
  std::fill_n(kind, n, 0);
  size_t tail = 0;
  for (int r = 0; r < rows; ++r) {
    const uint8_t* tr = type + static_cast<size_t>(r) * cols;
    uint8_t* kr = kind + (r + 1) * S + 1;
    for (int c = 0; c < cols; ++c) {
      kr[c] = tr[c] == kCellFree ? 1 : (tr[c] == kCellDirichlet ? 2 | 4 : 0);
      if (tr[c] == kCellDirichlet) queue_[tail++] = static_cast<int32_t>((r + 1) * S + c + 1);
    }
  }
  size_t head = 0;
  while (head < tail) {
    const long p = queue_[head++];
    for (int k = 0; k < 8; ++k) {
      const long q = p + off[k];
      if (kind[q] != 1 || !cpl(p, k)) continue;
      kind[q] |= 4;
      queue_[tail++] = static_cast<int32_t>(q);
    }
  }
  for (int r = 0; r < rows; ++r) {
    const uint8_t* kr = kind + (r + 1) * S + 1;
    uint8_t* rr = reached_.data() + static_cast<size_t>(r) * cols;
    for (int c = 0; c < cols; ++c) rr[c] = (kr[c] & 4) ? 1 : 0;
  }
  int active = 0, n_irr = 0;
  // Irregular cells grouped by row and column parity (the smoother's order).
  for (int r = 0; r < rows; ++r)
    for (int cx = 0; cx < 2; ++cx) {
      irr_row_[2 * r + cx] = n_irr;
      for (int c = cx; c < cols; c += 2) {
        const long p = static_cast<long>(r + 1) * S + c + 1;
        if (kind[p] != (1 | 4)) continue;  // free and reached
        double d = 0;
        uint8_t m = 0, dm = 0;
        bool irregular = false;
        for (int k = 0; k < 8; ++k) {
          const uint8_t kq = kind[p + off[k]];
          if (kq == 0) continue;
          if (!cpl(p, k)) {
            // A free neighbour that is not coupled would wrongly enter the constant stencil.
            if (kq == (1 | 4)) irregular = true;
            continue;
          }
          d += kW[k];
          if (kq & 2)
            dm |= static_cast<uint8_t>(1u << k);
          else if (kq & 4)
            m |= static_cast<uint8_t>(1u << k);
        }
        L.diag[p] = d;
        L.inv[p] = 1.0 / d;
        mask_[p] = m;
        dmask_[p] = dm;
        if (irregular) irregular_[n_irr++] = static_cast<int32_t>(p);
        ++active;
      }
    }
  irr_row_[2 * rows] = n_irr;
  L.active = active;
  (void)phi;
}

// b of the fine level: the Dirichlet neighbours' values moved to the right-hand side; and the warm
// start (finite values only) for the unknowns.
void LaplaceSolver::dirichlet_rhs(const uint8_t* type, const double* phi) {
  const Level& L = levels_[0];
  const long S = L.stride;
  const long off[8] = {1, -1, S, -S, S + 1, S - 1, -S + 1, -S - 1};
  const size_t n = padded_size(L.rows, L.cols);
  std::fill_n(pb_.begin(), n, 0.0);
  std::fill_n(px_.begin(), n, 0.0);
  const int cols = L.cols;
  double bnorm2 = 0;
  for (int r = 0; r < L.rows; ++r) {
    const long p0 = static_cast<long>(r + 1) * S + 1;
    for (int c = 0; c < cols; ++c) {
      const long p = p0 + c;
      if (L.diag[p] == 0) continue;
      const double v = phi[r * cols + c];
      px_[p] = std::isfinite(v) ? v : 0.0;
      const uint8_t dm = dmask_[p];
      if (!dm) continue;
      double b = 0;
      for (int k = 0; k < 8; ++k)
        if (dm & (1u << k)) {
          const long q = p + off[k];
          b += kW[k] * phi[(q / S - 1) * cols + (q % S - 1)];
        }
      pb_[p] = b;
      bnorm2 += b * b;
    }
  }
  bnorm2_ = bnorm2;
  (void)type;
}

// Operator-dependent interpolation weights from level l + 1 to level l (Dendy's black-box rule):
// a point on a coarse row between two coarse points takes the stencil collapsed along the column
// (and vice versa); a point between four coarse points averages its eight (already interpolated)
// neighbours with its own stencil weights. Couplings to walls are zero, so nothing crosses them.
void LaplaceSolver::interpolation(int l) {
  Level& L = levels_[l];
  const long S = L.stride;
  const size_t n = padded_size(L.rows, L.cols);
  for (auto& pw : L.pw) std::fill_n(pw.begin(), n, 0.f);
  std::fill_n(adopted_.begin(), padded_size((L.rows + 1) / 2, (L.cols + 1) / 2), 0);
  auto coef = [&](long p, int k) { return level_coef(l, p, k); };
  // Two-parent rule: weights = collapsed couplings / (diagonal minus the collapsed direction).
  // A weight toward a coarse position that is not an unknown is never used (its x is 0). Handing
  // it to the other parent instead (to keep constants exact along walls) was tried and cost 50 %
  // more iterations on rock fields.
  auto split = [](double a, double b, double den, float* wa, float* wb) {
    if (!(den > 0)) return;  // e.g. a one-cell corridor across the coarse direction: an orphan
    *wa = static_cast<float>(a / den);
    *wb = static_cast<float>(b / den);
  };
  float* pw0 = L.pw[0].data();
  float* pw1 = L.pw[1].data();
  float* pw2 = L.pw[2].data();
  for (int r = 0; r < L.rows; ++r)
    for (int c = 0; c < L.cols; ++c) {
      const long p = static_cast<long>(r + 1) * S + c + 1;
      const double d = L.diag[p];
      if (d == 0) continue;
      if (!(r & 1) && !(c & 1)) {
        pw0[p] = 1.f;
      } else if (!(r & 1)) {  // between W and E coarse points
        const double cw = coef(p, 1) + coef(p, 5) + coef(p, 7);
        const double ce = coef(p, 0) + coef(p, 4) + coef(p, 6);
        const double den = d - coef(p, 2) - coef(p, 3);
        split(cw, ce, den, &pw0[p], &pw1[p]);
      } else if (!(c & 1)) {  // between S and N coarse points
        const double cs = coef(p, 3) + coef(p, 6) + coef(p, 7);
        const double cn = coef(p, 2) + coef(p, 4) + coef(p, 5);
        const double den = d - coef(p, 0) - coef(p, 1);
        split(cs, cn, den, &pw0[p], &pw2[p]);
      }
    }
  four_parent_weights(l);
  if (adopt_orphans(l)) four_parent_weights(l);
}

// Points between four coarse points (odd row and column): the average of their eight neighbours'
// interpolations with their own stencil weights. Adopted points (adopted_ of their block) keep
// their unit weight.
void LaplaceSolver::four_parent_weights(int l) {
  Level& L = levels_[l];
  const long S = L.stride, SC = (L.cols + 1) / 2 + 2;
  auto coef = [&](long p, int k) { return level_coef(l, p, k); };
  float* pw0 = L.pw[0].data();
  float* pw1 = L.pw[1].data();
  float* pw2 = L.pw[2].data();
  float* pw3 = L.pw[3].data();
  for (int r = 1; r < L.rows; r += 2)
    for (int c = 1; c < L.cols; c += 2) {
      const long p = static_cast<long>(r + 1) * S + c + 1;
      const double d = L.diag[p];
      if (d == 0 || adopted_[static_cast<long>((r >> 1) + 1) * SC + (c >> 1) + 1] == p) continue;
      const double e = coef(p, 0), w = coef(p, 1), nn = coef(p, 2), s = coef(p, 3);
      double q0 = w * pw0[p - 1] + s * pw0[p - S] + coef(p, 7) * pw0[p - S - 1];
      double q1 = e * pw0[p + 1] + s * pw1[p - S] + coef(p, 6) * pw0[p - S + 1];
      double q2 = w * pw2[p - 1] + nn * pw0[p + S] + coef(p, 5) * pw0[p + S - 1];
      double q3 = e * pw2[p + 1] + nn * pw1[p + S] + coef(p, 4) * pw0[p + S + 1];
      const double scale = 1.0 / d;
      pw0[p] = static_cast<float>(q0 * scale);
      pw1[p] = static_cast<float>(q1 * scale);
      pw2[p] = static_cast<float>(q2 * scale);
      pw3[p] = static_cast<float>(q3 * scale);
    }
}

// A point with no interpolation weight at all (an "orphan": e.g. a one-cell corridor along an odd
// row, whose coarse positions are all walls) gets no coarse correction, so an error that is smooth
// along such a corridor decays only by relaxation (the PCG stall on the Mars rock fields and along
// narrow border strips). When the coarse point of the orphan's own 2x2 block has no fine point of
// its own (a wall, Dirichlet or unreached cell), the orphan becomes that coarse point (weight 1,
// like an aggregate representative), so the corridor is carried to the next level; the four-parent
// weights are then recomputed so that its neighbours interpolate from it. Returns true if any
// point was adopted.
bool LaplaceSolver::adopt_orphans(int l) {
  Level& L = levels_[l];
  const long S = L.stride, SC = (L.cols + 1) / 2 + 2;
  float* pw[4] = {L.pw[0].data(), L.pw[1].data(), L.pw[2].data(), L.pw[3].data()};
  bool any = false;
  for (int r = 0; r < L.rows; ++r)
    for (int c = 0; c < L.cols; ++c) {
      const long p = static_cast<long>(r + 1) * S + c + 1;
      if (L.diag[p] == 0 || pw[0][p] != 0 || pw[1][p] != 0 || pw[2][p] != 0 || pw[3][p] != 0)
        continue;
      const long canon = static_cast<long>((r & ~1) + 1) * S + (c & ~1) + 1;
      const long P = static_cast<long>((r >> 1) + 1) * SC + (c >> 1) + 1;
      if (L.diag[canon] != 0 || adopted_[P] != 0) continue;
      adopted_[P] = static_cast<int32_t>(p);
      pw[0][p] = 1.f;
      any = true;
    }
  return any;
}

// Index tables of galerkin(). Pair {I, I + (dr, dc)}, t = 3 (dr + 1) + dc + 1: destination array
// and offset from I (canonical slot: the lower cell of the pair holds E/N/NE/NW) and factor
// (diagonal 1, else -1/2). base: window index (4 x 4, row-major, from (R - 1, C - 1)) of fine
// neighbour k's parent 0, by the parity (r & 1, c & 1) of the fine point.
struct LaplaceSolver::GalerkinTables {
  double* dst[9];
  long dst_off[9];
  double dst_f[9];
  int base[2][2][8];
  explicit GalerkinTables(Level* C) {
    const long SC = C->stride;
    for (int dr = -1; dr <= 1; ++dr)
      for (int dc = -1; dc <= 1; ++dc) {
        const int t = 3 * (dr + 1) + dc + 1;
        const bool up = dr > 0 || (dr == 0 && dc > 0);
        const int ur = up ? dr : -dr, uc = up ? dc : -dc;
        const int slot = ur == 0 ? 0 : (uc == 0 ? 1 : (uc > 0 ? 2 : 3));
        dst[t] = dr == 0 && dc == 0 ? C->diag.data() : C->w[slot].data();
        dst_off[t] = up ? 0 : dr * SC + dc;
        dst_f[t] = dr == 0 && dc == 0 ? 1.0 : -0.5;
      }
    for (int pr = 0; pr < 2; ++pr)
      for (int pc = 0; pc < 2; ++pc)
        for (int k = 0; k < 8; ++k)
          base[pr][pc][k] = 4 * (((pr + kDr[k]) >> 1) + 1) + ((pc + kDc[k]) >> 1) + 1;
  }
};

// Galerkin coarse operator A_c = Pᵀ A P of level l into level l + 1. Every product
// P(f,I) A(f,g) P(g,J) is added to the slot of the pair {I, J}; each off-diagonal pair is reached
// from both sides, so the slots get half of each product (exactly symmetric result). This is most
// of the setup cost (a third of a 10-iteration solve when written with per-term index arithmetic),
// so the index work is done by tables (GalerkinTables).
void LaplaceSolver::galerkin(int l) {
  const Level& F = levels_[l];
  Level& C = levels_[l + 1];
  C.rows = (F.rows + 1) / 2;
  C.cols = (F.cols + 1) / 2;
  C.stride = C.cols + 2;
  const size_t nc = padded_size(C.rows, C.cols);
  std::fill_n(C.diag.begin(), nc, 0.0);
  for (auto& w : C.w) std::fill_n(w.begin(), nc, 0.0);
  const long S = F.stride, SC = C.stride;
  const long off[8] = {1, -1, S, -S, S + 1, S - 1, -S + 1, -S - 1};
  const float* pw[4] = {F.pw[0].data(), F.pw[1].data(), F.pw[2].data(), F.pw[3].data()};
  GalerkinTables tab(&C);
  for (int r = 0; r < F.rows; ++r)
    for (int c = 0; c < F.cols; ++c) {
      const long p = static_cast<long>(r + 1) * S + c + 1;
      const double d = F.diag[p];
      if (d == 0) continue;
      double a[8];
      level_coefs(l, p, a);
      // v: (A P)(f, J) for J in the window.
      double v[16];
      for (double& e : v) e = 0.0;
      v[5] = d * pw[0][p];
      v[6] = d * pw[1][p];
      v[9] = d * pw[2][p];
      v[10] = d * pw[3][p];
      const int* bk = tab.base[r & 1][c & 1];
      for (int k = 0; k < 8; ++k) {
        if (a[k] == 0) continue;
        const long g = p + off[k];
        const int b0 = bk[k];
        v[b0] -= a[k] * pw[0][g];
        v[b0 + 1] -= a[k] * pw[1][g];
        v[b0 + 4] -= a[k] * pw[2][g];
        v[b0 + 5] -= a[k] * pw[3][g];
      }
      for (int q = 0; q < 4; ++q) {
        const double wi = pw[q][p];
        if (wi == 0) continue;
        const int iv = 4 * (1 + (q >> 1)) + 1 + (q & 1);  // I in the window
        const long PI = static_cast<long>((r >> 1) + (q >> 1) + 1) * SC + (c >> 1) + (q & 1) + 1;
        for (int t = 0; t < 9; ++t) {
          const int jv = iv + 4 * (t / 3 - 1) + t % 3 - 1;
          tab.dst[t][PI + tab.dst_off[t]] += tab.dst_f[t] * (wi * v[jv]);
        }
      }
    }
  int active = 0;
  for (size_t i = 0; i < nc; ++i) {
    C.inv[i] = C.diag[i] > 0 ? 1.0 / C.diag[i] : 0.0;
    active += C.diag[i] > 0;
  }
  C.active = active;
}

double LaplaceSolver::apply_fine(const double* __restrict x, double* __restrict y) const {
  const Level& L = levels_[0];
  const long s = L.stride;
  const double* __restrict diag = L.diag.data();
  double xy = 0;  // x · A x, fused for PCG
  for (int r = 0; r < L.rows; ++r) {
    const long p0 = (r + 1) * s + 1;
    for (long p = p0; p < p0 + L.cols; ++p) {
      const double acc = 4.0 * (x[p + 1] + x[p - 1] + x[p + s] + x[p - s]) + x[p + s + 1] +
                         x[p + s - 1] + x[p - s + 1] + x[p - s - 1];
      const double v = diag[p] > 0 ? diag[p] * x[p] - acc : 0.0;
      y[p] = v;
      xy += x[p] * v;
    }
  }
  const long off[8] = {1, -1, s, -s, s + 1, s - 1, -s + 1, -s - 1};
  for (int i = 0; i < irr_row_[2 * L.rows]; ++i) {
    const long p = irregular_[i];
    double acc = 0;
    for (int k = 0; k < 8; ++k)
      if (mask_[p] & (1u << k)) acc += kW[k] * x[p + off[k]];
    const double v = diag[p] * x[p] - acc;
    xy += x[p] * (v - y[p]);
    y[p] = v;
  }
  return xy;
}

// Gauss-Seidel in four colours (2x2 pattern): cells of one colour never neighbour each other in
// the 9-point stencil, so a colour has no loop-carried dependence. Forward = colours 0..3,
// backward = 3..0, so the V-cycle is symmetric (a valid PCG preconditioner). The colours are
// pipelined row by row (even row r + 1, then odd row r), which gives exactly the same result as
// four separate colour passes but streams the level through the cache once instead of four times.
void LaplaceSolver::row_smooth(int l, int r, int cx) {
  Level& L = levels_[l];
  const long s = L.stride;
  double* __restrict x = L.x.data();
  const double* __restrict b = L.b.data();
  const double* __restrict inv = L.inv.data();
  const long p0 = (r + 1) * s + 1, p1 = p0 + L.cols;
  if (l == 0) {
    for (long p = p0 + cx; p < p1; p += 2) {
      const double acc = 4.0 * (x[p + 1] + x[p - 1] + x[p + s] + x[p - s]) + x[p + s + 1] +
                         x[p + s - 1] + x[p - s + 1] + x[p - s - 1];
      x[p] = (b[p] + acc) * inv[p];  // inactive: inv = 0, b = 0 -> stays 0
    }
    const long off[8] = {1, -1, s, -s, s + 1, s - 1, -s + 1, -s - 1};
    const int row_slot = 2 * r + cx;
    for (int i = irr_row_[row_slot]; i < irr_row_[row_slot + 1]; ++i) {
      const long p = irregular_[i];
      double acc = b[p];
      for (int k = 0; k < 8; ++k)
        if (mask_[p] & (1u << k)) acc += kW[k] * x[p + off[k]];
      x[p] = acc * inv[p];
    }
    return;
  }
  const double* __restrict we = L.w[0].data();
  const double* __restrict wn = L.w[1].data();
  const double* __restrict wne = L.w[2].data();
  const double* __restrict wnw = L.w[3].data();
  for (long p = p0 + cx; p < p1; p += 2) {
    const double acc = we[p] * x[p + 1] + we[p - 1] * x[p - 1] + wn[p] * x[p + s] +
                       wn[p - s] * x[p - s] + wne[p] * x[p + s + 1] +
                       wne[p - s - 1] * x[p - s - 1] + wnw[p] * x[p + s - 1] +
                       wnw[p - s + 1] * x[p - s + 1];
    x[p] = (b[p] + acc) * inv[p];
  }
}

void LaplaceSolver::smooth(int l, bool forward) {
  const int rows = levels_[l].rows;
  if (forward) {  // colours 0, 1 (even rows), then 2, 3 (odd rows)
    row_smooth(l, 0, 0);
    row_smooth(l, 0, 1);
    for (int r = 1; r < rows; r += 2) {
      if (r + 1 < rows) {
        row_smooth(l, r + 1, 0);
        row_smooth(l, r + 1, 1);
      }
      row_smooth(l, r, 0);
      row_smooth(l, r, 1);
    }
  } else {  // colours 3, 2 (odd rows), then 1, 0 (even rows)
    for (int r = 1; r < rows + 1; r += 2) {
      if (r < rows) {
        row_smooth(l, r, 1);
        row_smooth(l, r, 0);
      }
      row_smooth(l, r - 1, 1);
      row_smooth(l, r - 1, 0);
    }
  }
}

// r = b - A x on the finest level in one pass (b = 0 = A x at inactive cells); returns r · r.
double LaplaceSolver::fine_residual(const double* __restrict x, const double* __restrict b,
                                    double* __restrict res) const {
  const Level& L = levels_[0];
  const long s = L.stride;
  const double* __restrict diag = L.diag.data();
  double rr = 0;
  for (int r = 0; r < L.rows; ++r) {
    const long p0 = (r + 1) * s + 1;
    for (long p = p0; p < p0 + L.cols; ++p) {
      const double acc = 4.0 * (x[p + 1] + x[p - 1] + x[p + s] + x[p - s]) + x[p + s + 1] +
                         x[p + s - 1] + x[p - s + 1] + x[p - s - 1];
      const double v = diag[p] > 0 ? b[p] + acc - diag[p] * x[p] : 0.0;
      res[p] = v;
      rr += v * v;
    }
  }
  const long off[8] = {1, -1, s, -s, s + 1, s - 1, -s + 1, -s - 1};
  for (int i = 0; i < irr_row_[2 * L.rows]; ++i) {
    const long p = irregular_[i];
    double acc = 0;
    for (int k = 0; k < 8; ++k)
      if (mask_[p] & (1u << k)) acc += kW[k] * x[p + off[k]];
    const double v = b[p] + acc - diag[p] * x[p];
    rr += v * v - res[p] * res[p];
    res[p] = v;
  }
  return rr;
}

void LaplaceSolver::residual(int l) {
  Level& L = levels_[l];
  if (l == 0) {
    fine_residual(L.x.data(), L.b.data(), L.r.data());
    return;
  }
  const long s = L.stride;
  const double* __restrict x = L.x.data();
  const double* __restrict b = L.b.data();
  const double* __restrict d = L.diag.data();
  const double* __restrict we = L.w[0].data();
  const double* __restrict wn = L.w[1].data();
  const double* __restrict wne = L.w[2].data();
  const double* __restrict wnw = L.w[3].data();
  double* __restrict res = L.r.data();
  for (int r = 0; r < L.rows; ++r) {
    const long p0 = (r + 1) * s + 1;
    for (long p = p0; p < p0 + L.cols; ++p) {
      const double acc = we[p] * x[p + 1] + we[p - 1] * x[p - 1] + wn[p] * x[p + s] +
                         wn[p - s] * x[p - s] + wne[p] * x[p + s + 1] +
                         wne[p - s - 1] * x[p - s - 1] + wnw[p] * x[p + s - 1] +
                         wnw[p - s + 1] * x[p - s + 1];
      res[p] = b[p] + acc - d[p] * x[p];  // inactive: all zero
    }
  }
}

// C.b = Pᵀ L.r, gathered per coarse point I = (R, C) from the fine points (2R + dr, 2C + dc),
// dr, dc in {-1, 0, 1}; I is their parent number q = 2 (dr < 0) + (dc < 0).
void LaplaceSolver::restrict_residual(int l) {
  const Level& L = levels_[l];
  Level& C = levels_[l + 1];
  const size_t nc = padded_size(C.rows, C.cols);
  std::fill_n(C.b.begin(), nc, 0.0);
  const long S = L.stride, SC = C.stride;
  const double* __restrict rr = L.r.data();
  double* __restrict cb = C.b.data();
  const float* __restrict p0 = L.pw[0].data();
  const float* __restrict p1 = L.pw[1].data();
  const float* __restrict p2 = L.pw[2].data();
  const float* __restrict p3 = L.pw[3].data();
  for (int R = 0; R < C.rows; ++R) {
    // Fine row 2R (padded index 2R + 1) and its neighbours; padding rows have r = 0 and pw = 0.
    const long fm = static_cast<long>(2 * R) * S, f0 = fm + S, fp = f0 + S;
    const long cr = static_cast<long>(R + 1) * SC + 1;
    for (int Cc = 0; Cc < C.cols; ++Cc) {
      const long c0 = 2 * Cc + 1;  // padded fine column of 2C
      const long a = fm + c0, m = f0 + c0, z = fp + c0;
      cb[cr + Cc] = p3[a - 1] * rr[a - 1] + p2[a] * rr[a] + p2[a + 1] * rr[a + 1] +
                    p1[m - 1] * rr[m - 1] + p0[m] * rr[m] + p0[m + 1] * rr[m + 1] +
                    p1[z - 1] * rr[z - 1] + p0[z] * rr[z] + p0[z + 1] * rr[z + 1];
    }
  }
}

// L.x += P C.x.
void LaplaceSolver::prolong_add(int l) {
  Level& L = levels_[l];
  const Level& C = levels_[l + 1];
  const long S = L.stride, SC = C.stride;
  double* __restrict x = L.x.data();
  const double* __restrict cx = C.x.data();
  const float* __restrict p0 = L.pw[0].data();
  const float* __restrict p1 = L.pw[1].data();
  const float* __restrict p2 = L.pw[2].data();
  const float* __restrict p3 = L.pw[3].data();
  for (int r = 0; r < L.rows; ++r) {
    const long pr = static_cast<long>(r + 1) * S + 1;
    const long cr = static_cast<long>((r >> 1) + 1) * SC + 1;
    for (int c = 0; c < L.cols; ++c) {
      const long p = pr + c, P = cr + (c >> 1);
      x[p] += p0[p] * cx[P] + p1[p] * cx[P + 1] + p2[p] * cx[P + SC] + p3[p] * cx[P + SC + 1];
    }
  }
}

const char* solve_method_name(SolveMethod m) {
  return m == SolveMethod::kSparseCholesky ? "sparse_cholesky" : "multigrid_pcg";
}

bool LaplaceSolver::direct_solve(double* wu, long* nnz_out, double* rel_out) {
  const Level& F = levels_[0];
  const size_t n = padded_size(F.rows, F.cols);
  const long S = F.stride;
  const long off[8] = {1, -1, S, -S, S + 1, S - 1, -S + 1, -S - 1};
  std::vector<int32_t> idx(n, -1);
  int m = 0;
  for (size_t p = 0; p < n; ++p)
    if (F.diag[p] > 0) idx[p] = m++;
  *rel_out = 0.0;
  if (m == 0) return true;
  std::vector<Eigen::Triplet<double>> trip;
  trip.reserve(static_cast<size_t>(m) * 9);
  Eigen::VectorXd rhs(m);
  for (size_t p = 0; p < n; ++p) {
    const int i = idx[p];
    if (i < 0) continue;
    trip.emplace_back(i, i, F.diag[p]);
    rhs(i) = pb_[p];
    for (int k = 0; k < 8; ++k) {
      const double w = fine_coef(static_cast<long>(p), k);
      if (w != 0) trip.emplace_back(i, idx[p + off[k]], -w);
    }
  }
  Eigen::SparseMatrix<double> A(m, m);
  A.setFromTriplets(trip.begin(), trip.end());
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(A);  // AMD ordering
  if (ldlt.info() != Eigen::Success) return false;
  const Eigen::VectorXd x = ldlt.solve(rhs);
  if (ldlt.info() != Eigen::Success || !x.allFinite()) return false;
  const double bn = rhs.norm();
  *rel_out = bn > 0 ? (rhs - A * x).norm() / bn : 0.0;
  for (size_t p = 0; p < n; ++p)
    if (idx[p] >= 0) px_[p] = x(idx[p]);
  // Work estimate: factorization Σ_j c_j² + two triangular solves 4 nnz(L), against ~18 flops per
  // cell of one 9-point sweep.
  const auto L = ldlt.matrixL();
  const Eigen::SparseMatrix<double>& Lm = L.nestedExpression();
  double flops = 0;
  for (int j = 0; j < Lm.outerSize(); ++j) {
    const double c = Lm.outerIndexPtr()[j + 1] - Lm.outerIndexPtr()[j];
    flops += c * c;
  }
  flops += 4.0 * Lm.nonZeros();
  *nnz_out = Lm.nonZeros();
  *wu += flops / (18.0 * static_cast<double>(n));
  return true;
}

void LaplaceSolver::coarse_factor() {
  Level& C = levels_[n_levels_ - 1];
  const size_t n = padded_size(C.rows, C.cols);
  int m = 0;
  for (size_t i = 0; i < n; ++i) coarse_index_[i] = C.diag[i] > 0 ? m++ : -1;
  coarse_n_ = m;
  if (m == 0) return;
  coarse_a_.topLeftCorner(m, m).setZero();
  const long s = C.stride;
  const long off[4] = {1, s, s + 1, s - 1};  // E, N, NE, NW
  for (size_t i = 0; i < n; ++i) {
    const int a = coarse_index_[i];
    if (a < 0) continue;
    coarse_a_(a, a) = C.diag[i];
    for (int k = 0; k < 4; ++k) {
      const double w = n_levels_ == 1 ? 0.0 : C.w[k][i];
      if (w == 0) continue;
      const int b = coarse_index_[i + off[k]];
      if (b >= 0) coarse_a_(a, b) = coarse_a_(b, a) = -w;
    }
  }
  if (n_levels_ == 1) {  // the fine level itself is the coarsest: couplings from the mask
    const long o8[8] = {1, -1, s, -s, s + 1, s - 1, -s + 1, -s - 1};
    for (size_t i = 0; i < n; ++i) {
      const int a = coarse_index_[i];
      if (a < 0) continue;
      for (int k = 0; k < 8; ++k) {
        const double w = fine_coef(static_cast<long>(i), k);
        const int b = w != 0 ? coarse_index_[i + o8[k]] : -1;
        if (b >= 0) coarse_a_(a, b) = -w;
      }
    }
  }
  // In-place Cholesky (SPD: every active cell is connected to a Dirichlet cell).
  Eigen::Ref<Eigen::MatrixXd> block = coarse_a_.topLeftCorner(m, m);
  Eigen::LLT<Eigen::Ref<Eigen::MatrixXd>> llt(block);
  (void)llt;
}

void LaplaceSolver::coarse_solve() {
  Level& C = levels_[n_levels_ - 1];
  const size_t n = padded_size(C.rows, C.cols);
  const int m = coarse_n_;
  for (size_t i = 0; i < n; ++i)
    if (coarse_index_[i] >= 0) coarse_rhs_(coarse_index_[i]) = C.b[i];
  if (m > 0) {
    auto v = coarse_rhs_.head(m);
    auto A = coarse_a_.topLeftCorner(m, m);
    A.triangularView<Eigen::Lower>().solveInPlace(v);
    A.triangularView<Eigen::Lower>().transpose().solveInPlace(v);
  }
  for (size_t i = 0; i < n; ++i)
    C.x[i] = coarse_index_[i] >= 0 ? coarse_rhs_(coarse_index_[i]) : 0.0;
}

void LaplaceSolver::vcycle(int l) {
  Level& L = levels_[l];
  const size_t n = padded_size(L.rows, L.cols);
  if (l == n_levels_ - 1) {
    if (coarse_dense_) {
      coarse_solve();
      return;
    }
    // Level cap reached (LaplaceSettings::max_levels): symmetric Gauss-Seidel on the last level.
    std::fill_n(L.x.begin(), n, 0.0);
    for (int s = 0; s < sweeps_; ++s) smooth(l, true);
    for (int s = 0; s < sweeps_; ++s) smooth(l, false);
    return;
  }
  std::fill_n(L.x.begin(), n, 0.0);
  for (int s = 0; s < sweeps_; ++s) smooth(l, true);
  residual(l);
  restrict_residual(l);
  vcycle(l + 1);
  prolong_add(l);
  for (int s = 0; s < sweeps_; ++s) smooth(l, false);
}

bool LaplaceSolver::setup_reusable(int rows, int cols, const uint8_t* type,
                                   const LaplaceSettings& st) const {
  const size_t cells = static_cast<size_t>(rows) * cols;
  return setup_valid_ && rows == last_rows_ && cols == last_cols_ &&
         st.max_levels == last_max_levels_ && std::memcmp(last_type_.data(), type, cells) == 0;
}

void LaplaceSolver::build_setup(int rows, int cols, const uint8_t* type, const double* phi,
                                const LaplaceSettings& st) {
  const size_t cells = static_cast<size_t>(rows) * cols;
  setup_valid_ = false;
  build_fine(rows, cols, type, phi);
  n_levels_ = 1;
  const int cap = st.max_levels > 0 ? st.max_levels : static_cast<int>(levels_.size());
  while (levels_[n_levels_ - 1].active > kCoarseMax &&
         n_levels_ < static_cast<int>(levels_.size()) && n_levels_ < cap) {
    interpolation(n_levels_ - 1);
    galerkin(n_levels_ - 1);
    ++n_levels_;
  }
  coarse_dense_ = levels_[n_levels_ - 1].active <= kCoarseMax;
  if (levels_[0].active > 0 && coarse_dense_) coarse_factor();
  last_max_levels_ = st.max_levels;
  std::memcpy(last_type_.data(), type, cells);
  last_rows_ = rows;
  last_cols_ = cols;
  setup_valid_ = true;
}

double LaplaceSolver::pcg_work_per_iteration(size_t n) const {
  // Work of one PCG iteration in fine-sweep equivalents: matvec 1, vector updates ~0.5, and per
  // V-cycle level 2 ν smoothing sweeps + residual + transfers (~0.5) scaled by the level's cells.
  double wu_iter = 1.5;
  for (int l = 0; l < n_levels_; ++l) {
    const double share = static_cast<double>(padded_size(levels_[l].rows, levels_[l].cols)) / n;
    wu_iter += (l + 1 < n_levels_ || !coarse_dense_ ? 2.0 * sweeps_ + 1.5 : 0.0) * share;
  }
  return wu_iter;
}

void LaplaceSolver::precondition() {  // pz = M^-1 pr
  Level& F = levels_[0];
  F.b.swap(pr_);
  vcycle(0);
  F.b.swap(pr_);
  F.x.swap(pz_);
}

bool LaplaceSolver::pcg_hopeless(int it, double rel, double rel_then, int span, double wu_iter,
                                 const LaplaceSettings& st) const {
  const double rate = std::pow(rel / rel_then, 1.0 / span);
  const double need_its = rate < 1 ? it + std::log(st.tolerance / rel) / std::log(rate) : 1e30;
  const double bound = st.max_work_units > 0 ? st.max_work_units : st.max_iterations * wu_iter;
  return need_its * wu_iter > bound;
}

int LaplaceSolver::pcg(size_t n, double bnorm, double rel0, double wu_iter, bool direct_ok,
                       const LaplaceSettings& st, double* rel_out, double* work_units) {
  double rel = rel0, rel_then = rel0;
  int it = 0;
  precondition();
  std::copy_n(pz_.begin(), n, pp_.begin());
  double rz = dot(pr_.data(), pz_.data(), n);
  *work_units = 1.0 + wu_iter;  // initial residual + preconditioning
  for (it = 1; it <= st.max_iterations; ++it) {
    if (st.max_work_units > 0 && *work_units + wu_iter > st.max_work_units) {
      --it;
      break;
    }
    *work_units += wu_iter;
    const double pq = apply_fine(pp_.data(), pq_.data());
    if (!(pq > 0)) break;
    const double alpha = rz / pq;
    double rr = 0;
    double* __restrict xv = px_.data();
    double* __restrict rv = pr_.data();
    const double* __restrict pv = pp_.data();
    const double* __restrict qv = pq_.data();
    for (size_t i = 0; i < n; ++i) {
      xv[i] += alpha * pv[i];
      rv[i] -= alpha * qv[i];
      rr += rv[i] * rv[i];
    }
    rel = std::sqrt(rr) / bnorm;
    st.progress("PCG", it, st.max_iterations, rel);
    if (rel <= st.tolerance || it == st.max_iterations) break;  // no preconditioning left unused
    // The rate predicts the total: switch to the direct solver at once if the bound (or
    // max_iterations) would be exceeded. The rate is that of the last 4 iterations: the first
    // iteration's drop (the point-source right-hand side is easy) says nothing about the
    // asymptotic rate (on a 40 % random field it hid a stall for 24 iterations).
    if (it % 8 == 4) rel_then = rel;
    if (it % 8 == 0 && direct_ok && pcg_hopeless(it, rel, rel_then, 4, wu_iter, st)) break;
    precondition();
    const double rz_new = dot(pr_.data(), pz_.data(), n);
    const double beta = rz_new / rz;
    rz = rz_new;
    double* __restrict pw = pp_.data();
    const double* __restrict zv = pz_.data();
    for (size_t i = 0; i < n; ++i) pw[i] = zv[i] + beta * pw[i];
  }
  *rel_out = rel;
  return it;
}

void LaplaceSolver::solve_active(size_t n, double wu_iter, const LaplaceSettings& st,
                                 SolveStats* out) {
  const Level& F = levels_[0];
  const double bnorm = std::sqrt(bnorm2_);
  const double rr0 = fine_residual(px_.data(), pb_.data(), pr_.data());  // r = b - A x
  double rel = bnorm > 0 ? std::sqrt(std::max(0.0, rr0)) / bnorm : 0.0;
  const bool direct_ok = st.direct_max_cells > 0 && F.active <= st.direct_max_cells;
  int it = 0;
  if (rel > st.tolerance && bnorm > 0)
    it = pcg(n, bnorm, rel, wu_iter, direct_ok, st, &rel, &out->work_units);
  out->iterations = std::max(0, std::min(it, st.max_iterations));
  out->relative_residual = rel;
  out->converged = rel <= st.tolerance;
  double drel = 0;
  if (!out->converged && direct_ok) st.progress("sparse Cholesky", 0, 0, rel);
  if (!out->converged && direct_ok &&
      direct_solve(&out->work_units, &out->direct_factor_nonzeros, &drel)) {
    out->method = SolveMethod::kSparseCholesky;
    rel = drel;
    out->relative_residual = rel;
    out->converged = rel <= std::max(st.tolerance, 1e-12);
  }
  out->budget_exhausted = !out->converged && std::isfinite(rel);
}

SolveStats LaplaceSolver::solve(int rows, int cols, const uint8_t* type, double* phi,
                                const LaplaceSettings& st) {
  SolveStats out;
  if (rows < 1 || cols < 1 || rows > max_rows_ || cols > max_cols_) return out;
  sweeps_ = std::max(1, st.smoothing_sweeps);
  // The operator depends on the cell types only: reuse the whole setup when they are unchanged.
  if (!setup_reusable(rows, cols, type, st)) {
    st.progress("multigrid setup", 0, 0, 0.0);
    build_setup(rows, cols, type, phi, st);
  }
  dirichlet_rhs(type, phi);
  out.active_cells = levels_[0].active;
  out.levels = n_levels_;
  const size_t n = padded_size(rows, cols);
  const double wu_iter = pcg_work_per_iteration(n);
  if (levels_[0].active > 0)
    solve_active(n, wu_iter, st, &out);
  else
    out.converged = true;
  copy_solution(rows, cols, type, px_.data(), phi);
  return out;
}

void LaplaceSolver::copy_solution(int rows, int cols, const uint8_t* type, const double* x,
                                  double* phi) const {
  const Level& F = levels_[0];
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      const int i = r * cols + c;
      if (type[i] == kCellDirichlet) continue;
      const size_t p = static_cast<size_t>(r + 1) * F.stride + c + 1;
      phi[i] = F.diag[p] > 0 ? x[p] : 0.0;
    }
}

JacobiReference::JacobiReference(int rows, int cols, const uint8_t* type, const double* phi)
    : rows_(rows),
      cols_(cols),
      type_(type, type + static_cast<size_t>(rows) * cols),
      s_(std::make_unique<LaplaceSolver>(rows, cols)) {
  s_->build_fine(rows, cols, type, phi);
  s_->dirichlet_rhs(type, phi);
  const size_t n = padded_size(rows, cols);
  b_ = s_->pb_;
  x_ = s_->px_;
  xn_.assign(n, 0.0);
  r_.assign(n, 0.0);
  bnorm_ = std::sqrt(dot(b_.data(), b_.data(), n));
  // The reference keeps its original form (the benchmark ratio is defined against it): eight
  // coupling weights per cell (0 for walls and Dirichlet neighbours), Eq. 3.49.
  w_.assign(n * 8, 0.f);
  for (size_t p = 0; p < n; ++p)
    for (int q = 0; q < 8; ++q)
      w_[p * 8 + q] = static_cast<float>(s_->fine_coef(static_cast<long>(p), q));
}

JacobiReference::~JacobiReference() = default;

int JacobiReference::active_cells() const { return s_->levels_[0].active; }

void JacobiReference::sweeps(int k) {
  const auto& F = s_->levels_[0];
  const size_t n = padded_size(rows_, cols_);
  const long S = F.stride;
  const long off[8] = {1, -1, S, -S, S + 1, S - 1, -S + 1, -S - 1};
  for (int it = 0; it < k; ++it) {
    // Eq. 3.50: φ^k = (Σ w φ^{k-1}) / Σ w, walls mirrored (they drop out).
    for (size_t p = 0; p < n; ++p) {
      const double d = F.diag[p];
      if (d == 0) continue;
      const float* wp = &w_[p * 8];
      double acc = b_[p];
      for (int q = 0; q < 8; ++q) acc += wp[q] * x_[p + off[q]];
      xn_[p] = acc / d;
    }
    x_.swap(xn_);
  }
}

double JacobiReference::relative_residual() const {
  const size_t n = padded_size(rows_, cols_);
  s_->apply_fine(x_.data(), r_.data());
  for (size_t i = 0; i < n; ++i) r_[i] = b_[i] - r_[i];
  return bnorm_ > 0 ? std::sqrt(dot(r_.data(), r_.data(), n)) / bnorm_ : 0.0;
}

void JacobiReference::copy_solution(double* phi) const {
  s_->copy_solution(rows_, cols_, type_.data(), x_.data(), phi);
}

SolveStats solve_jacobi(int rows, int cols, const uint8_t* type, double* phi,
                        const LaplaceSettings& st) {
  JacobiReference j(rows, cols, type, phi);
  SolveStats out;
  out.active_cells = j.active_cells();
  out.levels = 1;
  double rel = j.relative_residual();
  int it = 0;
  while (rel > st.tolerance && it < st.max_iterations) {
    const int k = std::min(16, st.max_iterations - it);
    j.sweeps(k);
    it += k;
    rel = j.relative_residual();
  }
  out.iterations = it;
  out.work_units = it;
  out.relative_residual = rel;
  out.converged = rel <= st.tolerance;
  j.copy_solution(phi);
  return out;
}

double laplace_relative_residual(int rows, int cols, const uint8_t* type, const double* phi) {
  LaplaceSolver s(rows, cols);
  s.build_fine(rows, cols, type, phi);
  s.dirichlet_rhs(type, phi);
  const size_t n = padded_size(rows, cols);
  std::vector<double> r(n, 0.0);
  s.apply_fine(s.px_.data(), r.data());
  for (size_t i = 0; i < n; ++i) r[i] = s.pb_[i] - r[i];
  const double bnorm = std::sqrt(dot(s.pb_.data(), s.pb_.data(), n));
  return bnorm > 0 ? std::sqrt(dot(r.data(), r.data(), n)) / bnorm : 0.0;
}

}  // namespace polibot::planner
