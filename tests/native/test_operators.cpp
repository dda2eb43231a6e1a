// Identities of the gradient and divergence operators (paper Section 5). Convergence studies are in
// tests/python/test_operators.py.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>

#include "segrefine/operators.h"
#include "test_meshes.h"

using namespace segrefine;

namespace {

Eigen::Matrix3d random_rotation(std::mt19937& rng) {
  std::normal_distribution<double> d;
  return Eigen::Quaterniond(d(rng), d(rng), d(rng), d(rng)).normalized().toRotationMatrix();
}

// Rotates every vertex by R, then translates by t.
Vertices transformed(const Vertices& V, const Eigen::Matrix3d& R, const Vec3& t) {
  Vertices out(V.rows(), 3);
  for (Eigen::Index i = 0; i < V.rows(); ++i) out.row(i) = (R * Vec3(V.row(i)) + t).transpose();
  return out;
}

// blockdiag(R, ..., R), 3n by 3n: rotates a stacked field x0, y0, z0, x1, ...
SparseMatrix block_rotation(const Eigen::Matrix3d& R, int n) {
  std::vector<Eigen::Triplet<double>> triplets;
  for (int v = 0; v < n; ++v)
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) triplets.emplace_back(3 * v + r, 3 * v + c, R(r, c));
  SparseMatrix B(3 * n, 3 * n);
  B.setFromTriplets(triplets.begin(), triplets.end());
  return B;
}

// max |A - B| / max |B| over all entries.
double relative_difference(const SparseMatrix& A, const SparseMatrix& B) {
  const Eigen::MatrixXd a = Eigen::MatrixXd(A), b = Eigen::MatrixXd(B);
  return (a - b).cwiseAbs().maxCoeff() / b.cwiseAbs().maxCoeff();
}

// max |A(row, :) - B(row, :)| / max |A(row, :)|; B may have extra columns (which must be empty in that row).
double relative_row_difference(const SparseMatrix& A, const SparseMatrix& B, int row) {
  const Eigen::RowVectorXd b = B.row(row);
  Eigen::RowVectorXd a = Eigen::RowVectorXd::Zero(b.size());
  a.head(A.cols()) = A.row(row);
  return (a - b).cwiseAbs().maxCoeff() / a.cwiseAbs().maxCoeff();
}

}  // namespace

// On a plane the surface gradient of a linear function a.p + c is exactly the tangential part of a, at every vertex:
// interior (quadratic fit), boundary and corners (2-ring or linear fits), on regular and jittered grids, any tilt.
TEST(GradientOperator, ExactForLinearFunctionsOnTiltedPlanes) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int trial = 0; trial < 6; ++trial) {
    auto mesh = test_meshes::grid(9, 7);
    if (trial % 2) test_meshes::jitter_grid(mesh, 9, 7, 0.35, trial);
    const Eigen::Matrix3d R = random_rotation(rng);
    const Vec3 shift(u(rng), u(rng), u(rng));
    const Vertices V = transformed(mesh.V, R, 10 * shift);
    const auto ops = build_operators(V, mesh.F);
    const Vec3 a(u(rng), u(rng), u(rng)), n = R.col(2);
    const Vec3 expected = a - a.dot(n) * n;
    Vector f(V.rows());
    for (Eigen::Index i = 0; i < V.rows(); ++i) f(i) = a.dot(Vec3(V.row(i))) + 3.0;
    const Vector g = ops.gradient * f;
    for (Eigen::Index i = 0; i < V.rows(); ++i)
      EXPECT_LT((g.segment<3>(3 * i) - expected).norm(), 1e-10 * a.norm()) << "trial " << trial << " vertex " << i;
  }
}

// The gradient lies in the fitted tangent plane; on a unit sphere that plane is within O(h^3) of the true one.
// Measured max |g.n|/|g| at icosphere level 4 (h = 0.075): 8.4e-6.
TEST(GradientOperator, TangentToTheSphere) {
  const auto mesh = test_meshes::icosphere(4);
  const auto ops = build_operators(mesh.V, mesh.F);
  Vector f(mesh.V.rows());
  for (Eigen::Index i = 0; i < f.size(); ++i)
    f(i) = mesh.V(i, 0) + mesh.V(i, 1) * mesh.V(i, 1) + std::sin(3 * mesh.V(i, 2));
  const Vector g = ops.gradient * f;
  for (Eigen::Index i = 0; i < f.size(); ++i) {
    const Vec3 gi = g.segment<3>(3 * i), normal = mesh.V.row(i);
    EXPECT_LT(std::abs(gi.dot(normal)), 2e-5 * gi.norm()) << "vertex " << i;
  }
}

// Constants have zero gradient on a curved, jittered patch (the fit reproduces constants exactly).
TEST(GradientOperator, AnnihilatesConstants) {
  auto mesh = test_meshes::grid(8, 8);
  test_meshes::jitter_grid(mesh, 8, 8, 0.3, 3);
  test_meshes::lift(mesh, [](double x, double y) { return std::sin(2 * x) * std::cos(3 * y); });
  const auto ops = build_operators(mesh.V, mesh.F);
  EXPECT_LT((ops.gradient * Vector::Constant(mesh.V.rows(), 5.0)).cwiseAbs().maxCoeff(), 1e-11);
}

// On a plane, the divergence of a linear tangent field X(p) = A p is exactly trace(P A P), P the projector.
TEST(DivergenceOperator, ExactForLinearFieldsOnTiltedPlanes) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  auto mesh = test_meshes::grid(8, 6);
  test_meshes::jitter_grid(mesh, 8, 6, 0.3, 5);
  const Eigen::Matrix3d R = random_rotation(rng);
  const Vertices V = transformed(mesh.V, R, Vec3(1, -2, 3));
  const auto ops = build_operators(V, mesh.F);
  const Vec3 n = R.col(2);
  const Eigen::Matrix3d P = Eigen::Matrix3d::Identity() - n * n.transpose();
  Eigen::Matrix3d A;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) A(r, c) = u(rng);
  Vector X(3 * V.rows());
  for (Eigen::Index i = 0; i < V.rows(); ++i) X.segment<3>(3 * i) = P * A * Vec3(V.row(i));
  const Vector d = ops.divergence * X;
  const double expected = (P * A * P).trace();
  for (Eigen::Index i = 0; i < V.rows(); ++i) EXPECT_NEAR(d(i), expected, 1e-10 * A.norm()) << "vertex " << i;
}

// The tangential projection of e_z on the unit sphere, X = e_z - z p, has divergence -2z (and X = grad z, so this is
// also the Laplacian of z). Measured at icosphere level 4: max error 4.4e-3, mean 7.5e-4 (convergence: pytest).
TEST(DivergenceOperator, TangentFieldOnTheSphere) {
  const auto mesh = test_meshes::icosphere(4);
  const auto ops = build_operators(mesh.V, mesh.F);
  const Eigen::Index n = mesh.V.rows();
  Vector X(3 * n), z(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Vec3 p = mesh.V.row(i);
    X.segment<3>(3 * i) = Vec3::UnitZ() - p.z() * p;
    z(i) = p.z();
  }
  const Vector divergence = ops.divergence * X, laplacian = ops.divergence * (ops.gradient * z);
  for (Eigen::Index i = 0; i < n; ++i) {
    EXPECT_NEAR(divergence(i), -2 * z(i), 6e-3) << "vertex " << i;
    EXPECT_NEAR(laplacian(i), -2 * z(i), 6e-3) << "vertex " << i;
  }
}

// Rigid motions: W_grad' = blockdiag(R) W_grad and W_div' = W_div blockdiag(R)^T, translation changes nothing.
TEST(Operators, RotateWithTheMesh) {
  std::mt19937 rng(3);
  auto mesh = test_meshes::grid(7, 7);
  test_meshes::jitter_grid(mesh, 7, 7, 0.3, 9);
  test_meshes::lift(mesh, [](double x, double y) { return 0.4 * std::sin(3 * x) * y; });
  const auto base = build_operators(mesh.V, mesh.F);
  const Eigen::Matrix3d R = random_rotation(rng);
  const auto moved = build_operators(transformed(mesh.V, R, Vec3(5, -7, 2)), mesh.F);
  const SparseMatrix B = block_rotation(R, static_cast<int>(mesh.V.rows()));
  EXPECT_LT(relative_difference(moved.gradient, B * base.gradient), 1e-11);
  EXPECT_LT(relative_difference(moved.divergence, SparseMatrix(base.divergence * SparseMatrix(B.transpose()))), 1e-11);
}

// Face windings flipped at random (an inconsistently oriented mesh) give the same operators.
TEST(Operators, IndependentOfFaceWinding) {
  std::mt19937 rng(5);
  for (const auto& mesh : {test_meshes::icosphere(3), [] {
                             auto m = test_meshes::grid(8, 8);
                             test_meshes::jitter_grid(m, 8, 8, 0.3, 2);
                             test_meshes::lift(m, [](double x, double y) { return x * x - y * y; });
                             return m;
                           }()}) {
    Faces flipped = mesh.F;
    for (Eigen::Index f = 0; f < flipped.rows(); ++f)
      if (rng() % 2) std::swap(flipped(f, 1), flipped(f, 2));
    const auto a = build_operators(mesh.V, mesh.F), b = build_operators(mesh.V, flipped);
    EXPECT_LT(relative_difference(b.gradient, a.gradient), 1e-12);
    EXPECT_LT(relative_difference(b.divergence, a.divergence), 1e-12);
  }
}

// A non-orientable surface gives, at every vertex, the same operator rows as an orientable patch of the same
// triangulation: the surface cut open along the column s = 1/2 (vertices there duplicated), with the faces of one
// half reversed so that the patch is consistently oriented across the non-orientable mesh's seam at s = 0.
// Only vertices whose 2-ring does not reach the cut are compared; they include those around the seam.
class NonOrientable : public ::testing::TestWithParam<bool> {};

TEST_P(NonOrientable, SameRowsAsAnOrientablePatch) {
  const bool klein = GetParam();
  const int ns = 24, nt = klein ? 16 : 6, cut = ns / 2;
  const double pi = 3.14159265358979323846;
  // Moebius strip, or the figure-8 immersion of the Klein bottle; both satisfy map(s + 1, 1 - t) = map(s, t).
  const auto map = [&](double s, double t) -> Vec3 {
    const double u = 2 * pi * s;
    if (!klein) {
      const double w = 0.6 * (t - 0.5);
      return {(1 + w * std::cos(u / 2)) * std::cos(u), (1 + w * std::cos(u / 2)) * std::sin(u), w * std::sin(u / 2)};
    }
    const double v = 2 * pi * t, r = 2 + std::cos(u / 2) * std::sin(v) - std::sin(u / 2) * std::sin(2 * v);
    return {r * std::cos(u), r * std::sin(u), std::sin(u / 2) * std::sin(v) + std::cos(u / 2) * std::sin(2 * v)};
  };
  const auto closed = test_meshes::parametric(ns, nt, true, true, klein, map);
  const int n = static_cast<int>(closed.V.rows()), rows = n / ns;  // vertex (i, j) is j * ns + i
  test_meshes::Mesh open{Vertices(n + rows, 3), closed.F};
  open.V.topRows(n) = closed.V;
  for (int j = 0; j < rows; ++j) open.V.row(n + j) = closed.V.row(j * ns + cut);
  for (Eigen::Index f = 0; f < open.F.rows(); ++f) {
    const int quad_column = static_cast<int>(f / 2) % ns;  // parametric() emits two faces per quad, row by row
    if (quad_column == cut - 1)
      for (int k = 0; k < 3; ++k)
        if (open.F(f, k) % ns == cut) open.F(f, k) = n + open.F(f, k) / ns;
    if (quad_column < cut) std::swap(open.F(f, 1), open.F(f, 2));
  }
  const auto a = build_operators(closed.V, closed.F), b = build_operators(open.V, open.F);
  ASSERT_EQ(b.topology.is_boundary_vertex[cut], 1);
  int compared = 0, near_seam = 0;
  for (int v = 0; v < n; ++v) {
    const int i = v % ns;
    if (std::abs(i - cut) < 3) continue;
    for (int c = 0; c < 3; ++c)
      EXPECT_LT(relative_row_difference(a.gradient, b.gradient, 3 * v + c), 1e-12) << "vertex " << v << " axis " << c;
    EXPECT_LT(relative_row_difference(a.divergence, b.divergence, v), 1e-12) << "vertex " << v;
    ++compared;
    near_seam += i <= 2 || i >= ns - 2;
  }
  EXPECT_GT(compared, n / 2);
  EXPECT_GT(near_seam, 0);
}

INSTANTIATE_TEST_SUITE_P(MoebiusAndKlein, NonOrientable, ::testing::Values(false, true),
                         [](const auto& info) { return info.param ? "KleinBottle" : "MoebiusStrip"; });

// The lean builds skip the matrices they are told to and give the full build's fits and other matrix bit for bit.
TEST(Operators, LeanBuildsSkipWhatIsNotAsked) {
  auto mesh = test_meshes::grid(9, 8);
  test_meshes::jitter_grid(mesh, 9, 8, 0.3, 4);
  test_meshes::lift(mesh, [](double x, double y) { return 0.3 * std::sin(4 * x) * std::cos(3 * y); });
  const auto full = build_operators(mesh.V, mesh.F);
  for (const bool gradient : {false, true})
    for (const bool divergence : {false, true}) {
      OperatorOptions which;
      which.gradient = gradient;
      which.divergence = divergence;
      const auto lean = build_operators(mesh.V, mesh.F, {}, which);
      EXPECT_EQ(lean.gradient.nonZeros() > 0, gradient);
      EXPECT_EQ(lean.divergence.nonZeros() > 0, divergence);
      if (gradient) EXPECT_EQ(relative_difference(lean.gradient, full.gradient), 0.0);
      if (divergence) EXPECT_EQ(relative_difference(lean.divergence, full.divergence), 0.0);
      ASSERT_EQ(lean.fits.size(), full.fits.size());
      for (size_t v = 0; v < full.fits.size(); ++v) {
        const LocalFit &a = lean.fits[v], &b = full.fits[v];
        EXPECT_EQ(a.kind, b.kind);
        EXPECT_EQ(std::vector<int>(a.support.begin(), a.support.end()),
                  std::vector<int>(b.support.begin(), b.support.end()));
        EXPECT_EQ(a.k_min, b.k_min) << "vertex " << v;
        EXPECT_EQ(a.k_max, b.k_max) << "vertex " << v;
        EXPECT_EQ(a.t1, b.t1);
        EXPECT_EQ(a.normal, b.normal);
      }
    }
}
