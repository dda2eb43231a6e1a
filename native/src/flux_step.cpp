#include "flux_step.h"

#include <algorithm>

namespace segrefine {
namespace {

using Points = Eigen::Map<Eigen::Matrix<double, 3, Eigen::Dynamic>>;

}  // namespace

void flux_terms(const SparseMatrix& flux, const Vector& phi, const Vector& flux_g, double epsilon, FluxWork& w) {
  const auto points = flux_g.size();
  w.grad.noalias() = flux * phi;
  Points grad(w.grad.data(), 3, points);
  w.face_q = (grad.colwise().squaredNorm().transpose().array() + epsilon * epsilon).sqrt();
  w.point_weight = flux_g.cwiseQuotient(w.face_q);
}

void weight_flux(FluxWork& w) {
  Points(w.grad.data(), 3, w.point_weight.size()).array().rowwise() *= w.point_weight.transpose().array();
}

bool linearised_step(const FlowBand& band, const SparseMatrix& flux, const SparseMatrix& divergence, double dt,
                     const Vector* inverse_lumped, FluxWork& w, int& max_iterations) {
  const int updated = band.updated_rows;
  const auto points = w.point_weight.size();
  w.weight.resize(3 * points);
  Points(w.weight.data(), 3, points).rowwise() = w.point_weight.transpose();
  w.update.resize(updated);
  // Linearised around phi^n: A = diag(norm) div diag(g / |grad|) grad, values beyond the updated rows held fixed,
  // so (I - dt A_uu) phi_u = phi_u^n + dt A_uf phi_f - dt nu g norm. Applied matrix-free.
  w.full = band.phi;  // values the solve holds fixed live in its tail
  auto apply_A = [&](const Vector& x_full, Vector& y) {
    w.grad.noalias() = flux * x_full;
    w.grad.array() *= w.weight.array();
    y.noalias() = divergence * w.grad;
    y.array() *= w.norm.array();
  };
  w.full.head(updated).setZero();
  apply_A(w.full, w.rhs);
  w.rhs *= dt;
  for (int i = 0; i < updated; ++i) w.rhs(i) += band.phi(i) - dt * band.balloon_rate(i) * w.norm(i);
  w.full.tail(w.full.size() - updated).setZero();
  auto apply_M = [&](const Vector& x, Vector& y) {
    w.full.head(updated) = x;
    apply_A(w.full, y);
    y = x - dt * y;
  };
  // diag(A)_ii = norm_i sum_k div(i, k) weight_k grad(k, i); rows are sorted, so grad(k, i) is a binary search.
  w.inverse_diagonal.resize(updated);
  for (int i = 0; i < updated; ++i) {
    double a = 0;
    for (SparseMatrix::InnerIterator it(divergence, i); it; ++it) {
      const int k = static_cast<int>(it.col());
      const int* begin = flux.innerIndexPtr() + flux.outerIndexPtr()[k];
      const int* end = flux.innerIndexPtr() + flux.outerIndexPtr()[k + 1];
      const int* found = std::lower_bound(begin, end, i);
      if (found != end && *found == i) a += it.value() * w.weight(k) * flux.valuePtr()[found - flux.innerIndexPtr()];
    }
    w.inverse_diagonal(i) = 1 / (1 - dt * w.norm(i) * a);
  }
  w.update = band.phi.head(updated);
  SolveReport solve;
  if (!inverse_lumped) {
    solve = bicgstab(apply_M, w.inverse_diagonal, w.rhs, w.update, 1e-6, 300, w.solver);
  } else {
    // Rows scaled by S = M / norm: S (I - dt A_uu) = S + dt P_u^T diag(area g / Q) P_u, symmetric positive definite.
    w.scale = inverse_lumped->cwiseProduct(w.norm).cwiseInverse();
    w.rhs.array() *= w.scale.array();
    w.inverse_diagonal.array() /= w.scale.array();
    auto apply_scaled = [&](const Vector& x, Vector& y) {
      apply_M(x, y);
      y.array() *= w.scale.array();
    };
    solve = conjugate_gradient(apply_scaled, w.inverse_diagonal, w.rhs, w.update, 1e-6, 300, w.solver);
  }
  max_iterations = std::max(max_iterations, solve.iterations);
  return solve.converged && w.update.allFinite();
}

}  // namespace segrefine
