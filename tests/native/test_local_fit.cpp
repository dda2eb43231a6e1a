// Local frames, fit selection (numerical note 2) and the curvature sign convention (note 4).
#include <gtest/gtest.h>

#include <Eigen/SVD>

#include "segrefine/operators.h"
#include "test_meshes.h"

using namespace segrefine;

namespace {

DifferentialOperators operators_of(const test_meshes::Mesh& mesh) { return build_operators(mesh.V, mesh.F); }

bool is_quadratic(FitKind kind) { return kind == FitKind::Quadratic || kind == FitKind::QuadraticTwoRing; }

}  // namespace

// Valence-6 interior vertices fit the 1-ring; corners (valence 2-3, fewer than 6 points) grow to the 2-ring.
TEST(LocalFit, SupportGrowsWhereTheOneRingIsTooSmall) {
  const int nx = 6, ny = 5;
  const auto ops = operators_of(test_meshes::grid(nx, ny));
  for (int v = 0; v < ops.topology.num_vertices; ++v) {
    const auto& fit = ops.fits[v];
    ASSERT_EQ(fit.support.front(), v);
    const size_t one_ring = ops.topology.vertex_neighbors[v].size() + 1;
    if (is_quadratic(fit.kind)) EXPECT_GE(fit.support.size(), 6u) << "vertex " << v;
    if (one_ring < 6) EXPECT_NE(fit.kind, FitKind::Quadratic) << "vertex " << v;
    if (!ops.topology.is_boundary_vertex[v]) EXPECT_EQ(fit.kind, FitKind::Quadratic) << "vertex " << v;
  }
  EXPECT_EQ(ops.fits[nx].kind, FitKind::QuadraticTwoRing);  // corner (1, 0): valence 2
}

// The 1-ring quadratic fit is kept exactly when the 2-norm condition number of its scaled design matrix is within
// max_condition (the cheaper Frobenius bound, larger by 1.5-2 here, must not decide near the threshold).
TEST(LocalFit, SelectionFollowsTheTwoNormConditionNumber) {
  auto mesh = test_meshes::grid(6, 6);
  test_meshes::jitter_grid(mesh, 6, 6, 0.2, 7);
  const int v = 3 * 7 + 3;  // interior
  const auto ops = operators_of(mesh);
  const LocalFit& fit = ops.fits[v];
  ASSERT_EQ(fit.kind, FitKind::Quadratic);
  const int n = static_cast<int>(fit.support.size());
  Eigen::MatrixXd uv(n, 2);
  for (int i = 0; i < n; ++i) {
    const Vec3 d = Vec3(mesh.V.row(fit.support[i])) - Vec3(mesh.V.row(v));
    uv.row(i) << d.dot(fit.t1), d.dot(fit.t2);
  }
  uv /= uv.rowwise().norm().maxCoeff();
  Eigen::MatrixXd A(n, 6);
  A << uv.col(0).cwiseAbs2(), uv.col(0).cwiseProduct(uv.col(1)), uv.col(1).cwiseAbs2(), uv, Vector::Ones(n);
  const Vector sigma = Eigen::JacobiSVD<Eigen::MatrixXd>(A).singularValues();
  const double condition = sigma(0) / sigma(5);
  for (const double factor : {1 + 1e-9, 1 - 1e-9}) {
    const auto lean = build_operators(mesh.V, mesh.F, FitOptions{factor * condition}, OperatorOptions{false, false});
    EXPECT_EQ(lean.fits[v].kind == FitKind::Quadratic, factor > 1) << "max_condition " << factor << " x " << condition;
  }
}

// A one-quad-wide strip has all its points on two lines, so no quadratic fits: every vertex falls back to a linear
// fit, which still differentiates linear functions exactly.
TEST(LocalFit, CollinearSupportFallsBackToLinear) {
  auto mesh = test_meshes::grid(8, 1);
  for (Eigen::Index i = 0; i < mesh.V.rows(); ++i) mesh.V.row(i) = Vec3(mesh.V(i, 0), 0.3 * mesh.V(i, 1), mesh.V(i, 1));
  const auto ops = operators_of(mesh);
  const Vec3 a(0.7, -1.3, 2.1), n = Vec3(0, -1, 0.3).normalized();
  Vector f(mesh.V.rows());
  for (Eigen::Index i = 0; i < f.size(); ++i) f(i) = a.dot(Vec3(mesh.V.row(i)));
  const Vector g = ops.gradient * f;
  for (int v = 0; v < ops.topology.num_vertices; ++v) {
    EXPECT_FALSE(is_quadratic(ops.fits[v].kind)) << "vertex " << v;
    EXPECT_EQ(ops.fits[v].k_min, 0.0);
    EXPECT_LT((Vec3(g.segment<3>(3 * v)) - (a - a.dot(n) * n)).norm(), 1e-10 * a.norm()) << "vertex " << v;
  }
}

// Frames are orthonormal and the normal is the sphere's (up to sign, which follows the winding).
TEST(LocalFit, OrthonormalFrames) {
  const auto mesh = test_meshes::icosphere(3);
  const auto ops = operators_of(mesh);
  for (int v = 0; v < ops.topology.num_vertices; ++v) {
    const auto& fit = ops.fits[v];
    Eigen::Matrix3d frame;
    frame << fit.t1, fit.t2, fit.normal;
    EXPECT_LT((frame.transpose() * frame - Eigen::Matrix3d::Identity()).norm(), 1e-12);
    EXPECT_GT(std::abs(fit.normal.dot(Vec3(mesh.V.row(v)))), 0.999);
  }
}

// A sphere of radius 2 with outward winding: outward normals and k_min = k_max = 1/R > 0 (convex).
// Measured at level 4: |k - 1/R| <= 0.0009; reversing every face flips the normals and the sign.
TEST(LocalFit, SphereIsConvexWithOutwardWinding) {
  auto mesh = test_meshes::icosphere(4);
  mesh.V *= 2.0;
  const auto outward = operators_of(mesh);
  for (int v = 0; v < outward.topology.num_vertices; ++v) {
    const auto& fit = outward.fits[v];
    EXPECT_GT(fit.normal.dot(Vec3(mesh.V.row(v))), 0) << "vertex " << v;
    EXPECT_NEAR(fit.k_min, 0.5, 2e-3) << "vertex " << v;
    EXPECT_NEAR(fit.k_max, 0.5, 2e-3) << "vertex " << v;
  }
  mesh.F.col(1).swap(mesh.F.col(2));
  const auto inward = operators_of(mesh);
  for (int v = 0; v < inward.topology.num_vertices; ++v) EXPECT_NEAR(inward.fits[v].k_max, -0.5, 2e-3);
}

// A valley z = |x - 1/2| / 2 seen from above (upward normals, as for the solid below) is a concave crease:
// k_min < 0 on it and zero on the flat sides; the ridge z = -|x - 1/2| / 2 is convex (k_min = 0, k_max > 0).
TEST(LocalFit, ConcaveCreaseHasNegativeMinimalCurvature) {
  const int nx = 12, ny = 8;
  for (const double sign : {1.0, -1.0}) {
    auto mesh = test_meshes::grid(nx, ny);
    test_meshes::lift(mesh, [&](double x, double) { return sign * 0.5 * std::abs(x - 0.5); });
    const auto ops = operators_of(mesh);
    for (int v = 0; v < ops.topology.num_vertices; ++v) {
      if (ops.topology.is_boundary_vertex[v]) continue;
      const auto& fit = ops.fits[v];
      ASSERT_GT(fit.normal.z(), 0);
      const int column = v % (nx + 1);
      if (column == nx / 2) {
        if (sign > 0) {
          EXPECT_LT(fit.k_min, -0.1) << "crease vertex " << v;
        } else {
          EXPECT_GT(fit.k_min, -1e-9) << "ridge vertex " << v;
          EXPECT_GT(fit.k_max, 0.1) << "ridge vertex " << v;
        }
      } else if (std::abs(column - nx / 2) > 2) {
        EXPECT_NEAR(fit.k_min, 0.0, 1e-9) << "flat vertex " << v;
        EXPECT_NEAR(fit.k_max, 0.0, 1e-9) << "flat vertex " << v;
      }
    }
  }
}

// The supports are views into storage the fits share: a copy outlives the original and still reads them.
TEST(LocalFit, SupportsSurviveCopies) {
  const auto mesh = test_meshes::grid(5, 4);
  LocalFits copy;
  std::vector<std::vector<int>> expected;
  {
    const auto ops = operators_of(mesh);
    for (const auto& fit : ops.fits) expected.emplace_back(fit.support.begin(), fit.support.end());
    copy = ops.fits;
  }
  ASSERT_EQ(copy.size(), expected.size());
  for (size_t v = 0; v < copy.size(); ++v) {
    EXPECT_EQ(std::vector<int>(copy[v].support.begin(), copy[v].support.end()), expected[v]);
    EXPECT_EQ(copy[v].support.front(), static_cast<int>(v));
  }
}

// A cone triangulated as a fan of n faces around its apex, inside two rings of quads split in two: a rim vertex's
// 1-ring is ill-conditioned for a quadratic (its points nearly on a line, and the apex), and its 2-ring through the
// apex would be the whole rim: a quadratic fitted over the whole cone, in O(n^2) over the fan. Every fit but the
// apex's (its own 1-ring) stays local: at most 64 points, none across the cone.
TEST(LocalFit, FitsNextToAWideFanStayLocal) {
  const int n = 3000;
  const double radii[] = {1.0, 1.05, 1.1};
  test_meshes::Mesh m;
  m.V.resize(1 + 3 * n, 3);
  m.V.row(0) << 0, 0, 0.5;
  for (int r = 0; r < 3; ++r)
    for (int i = 0; i < n; ++i)
      m.V.row(1 + r * n + i) << radii[r] * std::cos(2 * M_PI * i / n), radii[r] * std::sin(2 * M_PI * i / n), 0;
  auto at = [&](int r, int i) { return 1 + r * n + (i % n); };
  m.F.resize(n + 4 * n, 3);
  int f = 0;
  for (int i = 0; i < n; ++i) m.F.row(f++) << 0, at(0, i), at(0, i + 1);
  for (int r = 0; r < 2; ++r)
    for (int i = 0; i < n; ++i) {
      m.F.row(f++) << at(r, i), at(r + 1, i), at(r + 1, i + 1);
      m.F.row(f++) << at(r, i), at(r + 1, i + 1), at(r, i + 1);
    }
  const DifferentialOperators ops = build_operators(m.V, m.F, {}, OperatorOptions{false, false});
  for (int v = 1; v < static_cast<int>(m.V.rows()); ++v) {
    const LocalFit& fit = ops.fits[v];
    EXPECT_LE(fit.support.size(), 64u) << v;
    for (int w : fit.support) EXPECT_LT((m.V.row(w) - m.V.row(v)).norm(), 1.2) << v;  // the apex is at 1.12
  }
}
