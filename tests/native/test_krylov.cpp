#include <gtest/gtest.h>

#include <Eigen/Dense>

#include "segrefine/krylov.h"

using namespace segrefine;

namespace {

// A fixed pseudo-random dense matrix with entries in [-1, 1].
Eigen::MatrixXd random_matrix(int n, unsigned seed) {
  Eigen::MatrixXd A(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      seed = seed * 1103515245u + 12345u;
      A(i, j) = static_cast<double>((seed >> 8) % 20001) / 10000.0 - 1.0;
    }
  return A;
}

SolveReport solve(const Eigen::MatrixXd& M, bool symmetric, Vector& x) {
  const Vector b = Vector::LinSpaced(M.rows(), -1.0, 2.0);
  const Vector inverse_diagonal = M.diagonal().cwiseInverse();
  auto apply = [&](const Vector& in, Vector& out) { out.noalias() = M * in; };
  KrylovWorkspace w;
  x = Vector::Zero(M.rows());
  return symmetric ? conjugate_gradient(apply, inverse_diagonal, b, x, 1e-10, 200, w)
                   : bicgstab(apply, inverse_diagonal, b, x, 1e-10, 200, w);
}

}  // namespace

TEST(Krylov, ConjugateGradientSolvesAnSpdSystem) {
  const int n = 60;
  const Eigen::MatrixXd R = random_matrix(n, 7);
  const Eigen::MatrixXd M = R.transpose() * R + 0.5 * Eigen::MatrixXd::Identity(n, n);  // SPD, condition ~1e3
  Vector x;
  const SolveReport report = solve(M, true, x);
  ASSERT_TRUE(report.converged);
  EXPECT_LE(report.iterations, 2 * n);  // n in exact arithmetic; rounding loses some conjugacy
  const Vector b = Vector::LinSpaced(n, -1.0, 2.0);
  EXPECT_LT((M * x - b).norm(), 1e-9 * b.norm());
}

TEST(Krylov, ConjugateGradientRefusesAnIndefiniteSystem) {
  Eigen::MatrixXd M = Eigen::MatrixXd::Identity(4, 4);
  M(3, 3) = -1;  // indefinite: p^T M p can vanish or turn negative
  M(0, 3) = M(3, 0) = 1.5;
  Vector x;
  EXPECT_FALSE(solve(M, true, x).converged);
  EXPECT_TRUE(x.allFinite());
}

TEST(Krylov, BicgstabSolvesANonSymmetricSystem) {
  const int n = 60;
  const Eigen::MatrixXd M = random_matrix(n, 11) + 12.0 * Eigen::MatrixXd::Identity(n, n);  // diagonally dominant
  Vector x;
  const SolveReport report = solve(M, false, x);
  ASSERT_TRUE(report.converged);
  const Vector b = Vector::LinSpaced(n, -1.0, 2.0);
  EXPECT_LT((M * x - b).norm(), 1e-9 * b.norm());
}

TEST(Krylov, ZeroRightHandSideGivesZero) {
  const Eigen::MatrixXd M = Eigen::MatrixXd::Identity(3, 3);
  auto apply = [&](const Vector& in, Vector& out) { out.noalias() = M * in; };
  KrylovWorkspace w;
  Vector x = Vector::Ones(3);
  EXPECT_TRUE(conjugate_gradient(apply, Vector::Ones(3), Vector::Zero(3), x, 1e-10, 10, w).converged);
  EXPECT_EQ(x, Vector::Zero(3));
}
