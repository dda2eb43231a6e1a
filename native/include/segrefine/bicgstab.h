// Matrix-free BiCGSTAB (van der Vorst 1992) with a diagonal (Jacobi) preconditioner, for the semi-implicit flow's
// non-symmetric band systems: applying M = I - dt A as products with the band operators is far cheaper than
// forming A = diag(|grad U|) W_div diag(g / |grad U|) W_grad as a sparse matrix every step.
#pragma once

#include <cmath>

#include "segrefine/types.h"

namespace segrefine {

struct SolveReport {
  int iterations = 0;
  double relative_residual = 0;
  bool converged = false;
};

// The solver's vectors, kept by the caller so that repeated solves allocate nothing.
struct BicgstabWorkspace {
  Vector r, r0, p, v, s, t, y, z;
};

// Solves M x = b. apply(x, y) writes y = M x; inverse_diagonal approximates 1 / diag(M); x holds the initial guess
// on entry and the solution on return. Stops at |b - M x| <= tolerance |b| or after max_iterations.
template <typename Apply>
SolveReport bicgstab(const Apply& apply, const Vector& inverse_diagonal, const Vector& b, Vector& x, double tolerance,
                     int max_iterations, BicgstabWorkspace& w) {
  SolveReport report;
  const double b_norm = b.norm();
  if (b_norm == 0) {
    x.setZero();
    report.converged = true;
    return report;
  }
  const Eigen::Index n = b.size();
  Vector &r = w.r, &r0 = w.r0, &p = w.p, &v = w.v, &s = w.s, &t = w.t, &y = w.y, &z = w.z;
  p.setZero(n);
  v.setZero(n);
  apply(x, r);
  r = b - r;  // in place: Eigen evaluates b - r element-wise without aliasing trouble
  r0 = r;
  double rho = 1, alpha = 1, omega = 1;
  for (report.iterations = 0; report.iterations < max_iterations; ++report.iterations) {
    report.relative_residual = r.norm() / b_norm;
    if (report.relative_residual <= tolerance) {
      report.converged = true;
      return report;
    }
    const double rho_next = r0.dot(r);
    if (rho_next == 0 || omega == 0) break;  // breakdown: the caller sees converged == false
    const double beta = (rho_next / rho) * (alpha / omega);
    rho = rho_next;
    p = r + beta * (p - omega * v);
    y.noalias() = inverse_diagonal.cwiseProduct(p);
    apply(y, v);
    alpha = rho / r0.dot(v);
    s = r - alpha * v;
    z.noalias() = inverse_diagonal.cwiseProduct(s);
    apply(z, t);
    const double tt = t.squaredNorm();
    omega = tt > 0 ? t.dot(s) / tt : 0;
    x += alpha * y + omega * z;
    r = s - omega * t;
  }
  report.relative_residual = r.norm() / b_norm;
  report.converged = report.relative_residual <= tolerance;
  return report;
}

}  // namespace segrefine
