// Matrix-free Krylov solvers with a diagonal (Jacobi) preconditioner for the semi-implicit flow's band systems:
// applying M = I - dt A as products with the band operators is far cheaper than forming A as a sparse matrix every
// step. The weak-form system scales to a symmetric positive definite one (conjugate gradients, one product per
// iteration); the paper's W_div W_grad is not symmetric (BiCGSTAB, van der Vorst 1992, two products).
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
struct KrylovWorkspace {
  Vector r, r0, p, v, s, t, y, z;
};

// A zero right-hand side has the solution zero (and no residual to scale the tolerance by).
inline bool solved_by_zero(const Vector& b, Vector& x, SolveReport& report) {
  if (b.squaredNorm() > 0) return false;
  x.setZero(b.size());
  report.converged = true;
  return true;
}

// Solves M x = b. apply(x, y) writes y = M x; inverse_diagonal approximates 1 / diag(M); x holds the initial guess
// on entry and the solution on return. Stops at |b - M x| <= tolerance |b| or after max_iterations.
template <typename Apply>
SolveReport bicgstab(const Apply& apply, const Vector& inverse_diagonal, const Vector& b, Vector& x, double tolerance,
                     int max_iterations, KrylovWorkspace& w) {
  SolveReport report;
  if (solved_by_zero(b, x, report)) return report;
  const double b_norm = b.norm();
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

// Solves M x = b for symmetric positive definite M, with the same conventions as bicgstab.
template <typename Apply>
SolveReport conjugate_gradient(const Apply& apply, const Vector& inverse_diagonal, const Vector& b, Vector& x,
                               double tolerance, int max_iterations, KrylovWorkspace& w) {
  SolveReport report;
  if (solved_by_zero(b, x, report)) return report;
  const double b_norm = b.norm();
  Vector &r = w.r, &z = w.z, &p = w.p, &v = w.v;
  apply(x, r);
  r = b - r;
  z.noalias() = inverse_diagonal.cwiseProduct(r);
  p = z;
  double rz = r.dot(z);
  for (report.iterations = 0; report.iterations < max_iterations; ++report.iterations) {
    report.relative_residual = r.norm() / b_norm;
    if (report.relative_residual <= tolerance) {
      report.converged = true;
      return report;
    }
    apply(p, v);
    const double pv = p.dot(v);
    if (!(pv > 0)) break;  // not positive definite (or breakdown): the caller sees converged == false
    const double alpha = rz / pv;
    x += alpha * p;
    r -= alpha * v;
    z.noalias() = inverse_diagonal.cwiseProduct(r);
    const double rz_next = r.dot(z);
    p = z + (rz_next / rz) * p;
    rz = rz_next;
  }
  report.relative_residual = r.norm() / b_norm;
  report.converged = report.relative_residual <= tolerance;
  return report;
}

}  // namespace segrefine
