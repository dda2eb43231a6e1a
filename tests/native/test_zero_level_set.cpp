#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "segrefine/zero_level_set.h"
#include "test_meshes.h"

using namespace segrefine;

namespace {

// The two-phase case: phase 0 where U < 0, phase 1 elsewhere, phi_0 = U and phi_1 = -U.
ZeroLevelSet two_phase(const test_meshes::Mesh& mesh, const MeshTopology& t, const std::function<double(Vec3)>& U) {
  Vector u(t.num_vertices);
  IntVector labels(t.num_vertices);
  for (int v = 0; v < t.num_vertices; ++v) {
    u[v] = U(mesh.V.row(v));
    labels[v] = u[v] < 0 ? 0 : 1;
  }
  return extract_zero_level_set(mesh.V, mesh.F, t, labels, [&](int v, int label) { return label == 0 ? u[v] : -u[v]; });
}

// Every point knows where it is: on its edge, inside its face, consistent with xyz; no consecutive duplicates.
void expect_well_formed(const test_meshes::Mesh& mesh, const MeshTopology& t, const ZeroLevelSet& z) {
  for (const auto& curve : z.curves) {
    EXPECT_LT(curve.label_a, curve.label_b);
    ASSERT_GE(curve.points.size(), curve.closed ? 3u : 2u);
    for (size_t i = 0; i < curve.points.size(); ++i) {
      const auto& p = curve.points[i];
      ASSERT_GE(p.face, 0);
      EXPECT_NEAR(p.barycentric.sum(), 1.0, 1e-12);
      EXPECT_GE(p.barycentric.minCoeff(), 0.0);
      const Vec3 from_face = p.barycentric[0] * Vec3(mesh.V.row(mesh.F(p.face, 0))) +
                             p.barycentric[1] * Vec3(mesh.V.row(mesh.F(p.face, 1))) +
                             p.barycentric[2] * Vec3(mesh.V.row(mesh.F(p.face, 2)));
      EXPECT_LT((from_face - p.xyz).norm(), 1e-12);
      if (p.edge >= 0) {
        EXPECT_GE(p.edge_t, 0.0);
        EXPECT_LE(p.edge_t, 1.0);
        const Vec3 on_edge =
            (1 - p.edge_t) * Vec3(mesh.V.row(t.edges(p.edge, 0))) + p.edge_t * Vec3(mesh.V.row(t.edges(p.edge, 1)));
        EXPECT_LT((on_edge - p.xyz).norm(), 1e-12);
        EXPECT_TRUE(t.edge_faces(p.edge, 0) == p.face || t.edge_faces(p.edge, 1) == p.face);
      }
      if (i > 0) EXPECT_NE(p.xyz, curve.points[i - 1].xyz);
    }
    if (curve.closed) EXPECT_NE(curve.points.front().xyz, curve.points.back().xyz);
  }
}

bool on_boundary(const MeshTopology& t, const CurvePoint& p) { return p.edge >= 0 && t.edge_faces(p.edge, 1) < 0; }

}  // namespace

TEST(ZeroLevelSet, CircleIsOneClosedCurveOfTheRightLength) {
  double previous = INFINITY;
  for (int n : {20, 40, 80}) {
    auto mesh = test_meshes::grid(n, n);
    const auto t = build_topology(mesh.V, mesh.F);
    const double r = 0.3;
    const auto z = two_phase(mesh, t, [&](const Vec3& x) { return (x - Vec3(0.5, 0.5, 0)).norm() - r; });
    ASSERT_EQ(z.curves.size(), 1u);
    EXPECT_TRUE(z.junctions.empty());
    const auto& curve = z.curves[0];
    EXPECT_TRUE(curve.closed);
    EXPECT_EQ(curve.label_a, 0);
    EXPECT_EQ(curve.label_b, 1);
    for (const auto& p : curve.points) EXPECT_GE(p.edge, 0);
    expect_well_formed(mesh, t, z);
    const double error = std::abs(curve_length(curve) - 2 * M_PI * r), h = 1.0 / n;
    EXPECT_LT(error, 1.5 * h * h) << "n " << n;  // second order, measured 1.0 h^2 (inscribed polygon)
    EXPECT_LT(error, 0.4 * previous) << "n " << n;
    previous = error;
  }
}

TEST(ZeroLevelSet, StraightLineIsOpenWithEndsOnTheBoundary) {
  for (double jitter : {0.0, 0.3}) {
    auto mesh = test_meshes::grid(25, 25);
    if (jitter > 0) test_meshes::jitter_grid(mesh, 25, 25, jitter, 11);
    const auto t = build_topology(mesh.V, mesh.F);
    const auto z = two_phase(mesh, t, [](const Vec3& x) { return 0.8 * x.x() + 0.6 * x.y() - 0.61; });
    ASSERT_EQ(z.curves.size(), 1u);
    const auto& curve = z.curves[0];
    EXPECT_FALSE(curve.closed);
    EXPECT_TRUE(on_boundary(t, curve.points.front()));
    EXPECT_TRUE(on_boundary(t, curve.points.back()));
    expect_well_formed(mesh, t, z);
    // A linear U is interpolated exactly: every point on the line, the length that of the chord across the square
    // (from (0.0125, 1) to (0.7625, 0)).
    for (const auto& p : curve.points) EXPECT_NEAR(0.8 * p.xyz.x() + 0.6 * p.xyz.y(), 0.61, 1e-12);
    EXPECT_NEAR(curve_length(curve), 1.25, 1e-12);
  }
}

// Three phases around p with linear phi_k = -u_k . (x - p): the boundaries are rays from p, meeting there.
TEST(ZeroLevelSet, ThreeSectorsMeetAtOneJunction) {
  const int n = 30;
  auto mesh = test_meshes::grid(n, n);
  test_meshes::jitter_grid(mesh, n, n, 0.2, 4);
  const auto t = build_topology(mesh.V, mesh.F);
  const Vec3 p(0.5123, 0.4871, 0);
  std::array<Vec3, 3> u;
  for (int k = 0; k < 3; ++k) u[k] = Vec3(std::cos(2 * M_PI * k / 3 + 0.3), std::sin(2 * M_PI * k / 3 + 0.3), 0);
  auto phi = [&](int v, int k) { return -u[k].dot(Vec3(mesh.V.row(v)) - p); };
  IntVector labels(t.num_vertices);
  for (int v = 0; v < t.num_vertices; ++v) {
    labels[v] = 0;
    for (int k = 1; k < 3; ++k)
      if (phi(v, k) < phi(v, labels[v])) labels[v] = k;
  }
  const auto z = extract_zero_level_set(mesh.V, mesh.F, t, labels, phi);
  ASSERT_EQ(z.junctions.size(), 1u);
  EXPECT_LT((z.junctions[0].xyz - p).norm(), 1e-12);
  EXPECT_EQ(z.junctions[0].edge, -1);
  ASSERT_EQ(z.curves.size(), 3u);
  expect_well_formed(mesh, t, z);
  std::set<std::pair<int, int>> pairs;
  for (const auto& curve : z.curves) {
    EXPECT_FALSE(curve.closed);
    pairs.insert({curve.label_a, curve.label_b});
    // One end is the junction, the other on the mesh boundary.
    const auto& first = curve.points.front();
    const auto& last = curve.points.back();
    EXPECT_TRUE((first.edge == -1 && on_boundary(t, last)) || (last.edge == -1 && on_boundary(t, first)));
    for (const auto& q : curve.points)
      EXPECT_NEAR(u[curve.label_a].dot(q.xyz - p), u[curve.label_b].dot(q.xyz - p), 1e-12);
  }
  EXPECT_EQ(pairs, (std::set<std::pair<int, int>>{{0, 1}, {0, 2}, {1, 2}}));
}

TEST(ZeroLevelSet, TwoDisjointCirclesAreTwoCurvesInEdgeOrder) {
  const auto mesh = test_meshes::grid(40, 40);
  const auto t = build_topology(mesh.V, mesh.F);
  auto U = [](const Vec3& x) {
    return std::min((x - Vec3(0.25, 0.3, 0)).norm() - 0.15, (x - Vec3(0.7, 0.65, 0)).norm() - 0.2);
  };
  const auto z = two_phase(mesh, t, U);
  ASSERT_EQ(z.curves.size(), 2u);
  expect_well_formed(mesh, t, z);
  for (const auto& curve : z.curves) EXPECT_TRUE(curve.closed);
  EXPECT_NEAR(curve_length(z.curves[0]), 2 * M_PI * 0.15, 2e-3);  // the lower circle crosses the lower edge ids
  EXPECT_NEAR(curve_length(z.curves[1]), 2 * M_PI * 0.2, 2e-3);
  // Deterministic: the same input gives the same output, point for point.
  const auto again = two_phase(mesh, t, U);
  ASSERT_EQ(again.curves.size(), 2u);
  for (int c = 0; c < 2; ++c) {
    ASSERT_EQ(again.curves[c].points.size(), z.curves[c].points.size());
    for (size_t i = 0; i < z.curves[c].points.size(); ++i) {
      EXPECT_EQ(again.curves[c].points[i].edge, z.curves[c].points[i].edge);
      EXPECT_EQ(again.curves[c].points[i].xyz, z.curves[c].points[i].xyz);
    }
  }
}

// A boundary through grid vertices (U = 0 there): crossings at t = 1 coincide at the shared vertex, and the
// duplicates must go without leaving degenerate curves.
TEST(ZeroLevelSet, BoundaryThroughVerticesHasNoDuplicatePoints) {
  const auto mesh = test_meshes::grid(10, 10);
  const auto t = build_topology(mesh.V, mesh.F);
  const auto z = two_phase(mesh, t, [](const Vec3& x) { return x.x() - 0.5; });
  ASSERT_EQ(z.curves.size(), 1u);
  expect_well_formed(mesh, t, z);
  for (const auto& p : z.curves[0].points) EXPECT_NEAR(p.xyz.x(), 0.5, 1e-12);
  EXPECT_NEAR(curve_length(z.curves[0]), 1.0, 1e-12);
}

// Unlabelled vertices (-1) are a phase of their own, here a disc inside phase 0 on a closed sphere.
TEST(ZeroLevelSet, UnlabelledIsAPhaseOnAClosedMesh) {
  const auto mesh = test_meshes::icosphere(3);
  const auto t = build_topology(mesh.V, mesh.F);
  Vector u(t.num_vertices);
  IntVector labels(t.num_vertices);
  for (int v = 0; v < t.num_vertices; ++v) {
    u[v] = mesh.V(v, 2) - 0.5;
    labels[v] = u[v] < 0 ? 0 : -1;
  }
  const auto z =
      extract_zero_level_set(mesh.V, mesh.F, t, labels, [&](int v, int label) { return label == 0 ? u[v] : -u[v]; });
  ASSERT_EQ(z.curves.size(), 1u);
  EXPECT_TRUE(z.curves[0].closed);
  EXPECT_EQ(z.curves[0].label_a, -1);
  EXPECT_EQ(z.curves[0].label_b, 0);
  expect_well_formed(mesh, t, z);
  EXPECT_NEAR(curve_length(z.curves[0]), 2 * M_PI * std::sqrt(0.75), 0.05);
  IntVector bad = labels;
  bad[0] = -2;
  EXPECT_THROW(extract_zero_level_set(mesh.V, mesh.F, t, bad, [](int, int) { return 0.0; }), std::invalid_argument);
}

TEST(ZeroLevelSet, RestrictedToTheVerticesAtTheBoundariesGivesTheSameNetwork) {
  // Three sectors plus a disc: junctions, open and closed curves. Looking only at the vertices next to another
  // label must give exactly the network the full edge scan gives.
  const int n = 30;
  auto mesh = test_meshes::grid(n, n);
  test_meshes::jitter_grid(mesh, n, n, 0.2, 5);
  const auto t = build_topology(mesh.V, mesh.F);
  auto phi = [&](int v, int k) {
    const Vec3 x = mesh.V.row(v);
    if (k == 3) return 6 * ((x - Vec3(0.75, 0.75, 0)).norm() - 0.15);  // a disc of radius ~0.09 in sector 0
    return -std::cos(2 * M_PI * k / 3) * (x.x() - 0.4) - std::sin(2 * M_PI * k / 3) * (x.y() - 0.4);
  };
  IntVector labels(t.num_vertices);
  std::vector<int> near;
  for (int v = 0; v < t.num_vertices; ++v) {
    labels[v] = 0;
    for (int k = 1; k < 4; ++k)
      if (phi(v, k) < phi(v, labels[v])) labels[v] = k;
  }
  for (int v = 0; v < t.num_vertices; ++v)
    for (int w : t.vertex_neighbors[v])
      if (labels[w] != labels[v]) {
        near.push_back(v);
        break;
      }
  const auto all = extract_zero_level_set(mesh.V, mesh.F, t, labels, phi);
  const auto restricted = extract_zero_level_set(mesh.V, mesh.F, t, labels, phi, &near);
  ASSERT_GE(all.curves.size(), 4u);
  EXPECT_EQ(all.junctions.size(), 1u);
  EXPECT_EQ(std::count_if(all.curves.begin(), all.curves.end(), [](const Curve& c) { return c.closed; }), 1);
  ASSERT_EQ(all.junctions.size(), restricted.junctions.size());
  ASSERT_EQ(all.curves.size(), restricted.curves.size());
  for (size_t c = 0; c < all.curves.size(); ++c) {
    ASSERT_EQ(all.curves[c].points.size(), restricted.curves[c].points.size());
    EXPECT_EQ(all.curves[c].closed, restricted.curves[c].closed);
    for (size_t i = 0; i < all.curves[c].points.size(); ++i)
      EXPECT_EQ(all.curves[c].points[i].xyz, restricted.curves[c].points[i].xyz);
  }
}
