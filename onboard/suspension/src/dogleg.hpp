#pragma once
// Powell dogleg trust-region for square systems on fixed-size Eigen types (no heap allocation).
// Written here because Eigen's unsupported HybridNonLinearSolver / LevenbergMarquardt allocate a
// QR decomposition per iteration (dynamic-size matrices), which the real-time path must not do.
// The step logic follows MINPACK's dogleg (Gauss-Newton step inside the radius, else the
// Cauchy/GN combination on the boundary); the Jacobian is recomputed every iteration.
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

namespace polibot::suspension::detail {

struct DoglegResult {
  bool converged = false;
  int iterations = 0;
  double residual_max = 0.0;
};

// residual(x, r) -> bool (false: undefined at x); jacobian(x, J) fills dr/dx.
// scale: natural size of each unknown (the trust region lives in x / scale).
template <int N, class Residual, class Jacobian>
DoglegResult dogleg(Eigen::Matrix<double, N, 1>& x, const Eigen::Matrix<double, N, 1>& scale,
                    const Residual& residual, const Jacobian& jacobian, int max_iterations,
                    double tolerance) {
  using Vec = Eigen::Matrix<double, N, 1>;
  using Mat = Eigen::Matrix<double, N, N>;
  DoglegResult out;
  Vec r, r_new, p, g, jg, x_new;
  Mat jac;
  if (!residual(x, r)) {
    out.residual_max = r.cwiseAbs().maxCoeff();
    return out;
  }
  double f = 0.5 * r.squaredNorm();
  double delta = 1.0;
  bool converged = r.cwiseAbs().maxCoeff() < tolerance;
  int it = 0;
  while (!converged && it < max_iterations) {
    ++it;
    jacobian(x, jac);
    jac = jac * scale.asDiagonal();
    Eigen::ColPivHouseholderQR<Mat> qr(jac);
    const Vec p_gn = qr.solve(-r);
    g = jac.transpose() * r;
    if (p_gn.allFinite() && p_gn.norm() <= delta) {
      p = p_gn;
    } else {
      jg = jac * g;
      const double alpha = g.squaredNorm() / std::max(jg.squaredNorm(), 1e-300);
      const Vec p_sd = -alpha * g;
      if (!p_gn.allFinite() || p_sd.norm() >= delta) {
        p = -(delta / std::max(g.norm(), 1e-300)) * g;
      } else {
        const Vec d = p_gn - p_sd;
        const double a = d.squaredNorm(), b = 2.0 * p_sd.dot(d),
                     c = p_sd.squaredNorm() - delta * delta;
        const double tau = (-b + std::sqrt(std::max(0.0, b * b - 4.0 * a * c))) / (2.0 * a);
        p = p_sd + tau * d;
      }
    }
    const double pnorm = p.norm();
    x_new = x + scale.cwiseProduct(p);
    const bool ok = residual(x_new, r_new);
    const double predicted = f - 0.5 * (r + jac * p).squaredNorm();
    const double f_new = 0.5 * r_new.squaredNorm();
    const double rho = (ok && predicted > 0.0) ? (f - f_new) / predicted : -1.0;
    if (rho < 0.25) {
      delta = 0.25 * pnorm;
    } else if (rho > 0.75 && pnorm > 0.99 * delta) {
      delta = std::min(2.0 * delta, 100.0);
    }
    if (ok && rho > 1e-4) {
      x = x_new;
      r = r_new;
      f = f_new;
    }
    converged = r.cwiseAbs().maxCoeff() < tolerance;
    if (delta < 1e-14) break;
  }
  out.converged = converged;
  out.iterations = it;
  out.residual_max = r.cwiseAbs().maxCoeff();
  return out;
}

}  // namespace polibot::suspension::detail
