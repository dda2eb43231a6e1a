#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "segrefine/mesh_topology.h"
#include "test_meshes.h"

using namespace segrefine;

namespace {

std::string error_of(const Vertices& V, const Faces& F) {
  try {
    build_topology(V, F);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

// A fan of faces around vertex 0 (at height apex_z) over k rim vertices on the unit circle: face i spans rim
// vertices slice[i] and slice[i] + 1, wound outward where flip[i] > 0 and the other way where it is negative.
test_meshes::Mesh fan(int k, const std::vector<int>& slice, const std::vector<int>& flip, double apex_z) {
  test_meshes::Mesh m;
  m.V.resize(k + 1, 3);
  m.V.row(0) << 0, 0, apex_z;
  for (int i = 0; i < k; ++i) m.V.row(i + 1) << std::cos(2 * M_PI * i / k), std::sin(2 * M_PI * i / k), 0;
  m.F.resize(static_cast<Eigen::Index>(slice.size()), 3);
  for (size_t i = 0; i < slice.size(); ++i) {
    const int a = slice[i] + 1, b = (slice[i] + 1) % k + 1;
    if (flip[i] > 0)
      m.F.row(i) << 0, a, b;
    else
      m.F.row(i) << b, a, 0;
  }
  return m;
}

}  // namespace

TEST(MeshTopology, GridCounts) {
  const auto mesh = test_meshes::grid(4, 3);  // 5 x 4 vertices, 24 faces
  const auto t = build_topology(mesh.V, mesh.F);
  EXPECT_EQ(t.num_vertices, 20);
  EXPECT_EQ(t.num_faces, 24);
  EXPECT_EQ(t.edges.rows(), 4 * 4 + 5 * 3 + 12);  // horizontal + vertical + diagonals
  int boundary = 0;
  for (char b : t.is_boundary_vertex) boundary += b;
  EXPECT_EQ(boundary, 14);
}

TEST(MeshTopology, ClosedSphereHasNoBoundary) {
  const auto mesh = test_meshes::icosphere(2);
  const auto t = build_topology(mesh.V, mesh.F);
  EXPECT_EQ(t.num_vertices - t.edges.rows() + t.num_faces, 2);  // Euler characteristic
  for (char b : t.is_boundary_vertex) EXPECT_FALSE(b);
  for (Eigen::Index e = 0; e < t.edges.rows(); ++e) EXPECT_GE(t.edge_faces(e, 1), 0);
}

TEST(MeshTopology, RejectsBadInputWithPreciseMessages) {
  const auto mesh = test_meshes::grid(2, 2);
  Vertices V = mesh.V;
  Faces F = mesh.F;
  EXPECT_EQ(error_of(Vertices(0, 3), Faces(0, 3)), "mesh has no vertices");
  EXPECT_EQ(error_of(V, Faces(0, 3)), "mesh has no faces");

  V(4, 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(error_of(V, F).find("vertex 4 has a non-finite coordinate"), std::string::npos);
  V = mesh.V;

  F(3, 2) = 99;
  EXPECT_NE(error_of(V, F).find("face 3 refers to vertex 99"), std::string::npos);
  F = mesh.F;
  F(2, 1) = F(2, 0);
  EXPECT_NE(error_of(V, F).find("face 2 repeats a vertex"), std::string::npos);
  F = mesh.F;

  V.row(F(5, 2)) = 0.5 * (V.row(F(5, 0)) + V.row(F(5, 1)));  // collinear corners
  EXPECT_NE(error_of(V, F).find("zero area"), std::string::npos);
}

TEST(MeshTopology, RejectsNonManifoldEdgeAndVertex) {
  // Three triangles on one edge.
  Vertices V(5, 3);
  V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, -1, 0, 0, 0, 1;
  Faces F(3, 3);
  F << 0, 1, 2, 1, 0, 3, 0, 1, 4;
  EXPECT_NE(error_of(V, F).find("edge (0, 1) is non-manifold"), std::string::npos);

  // Two triangles touching at one vertex (a bow tie).
  Vertices W(5, 3);
  W << 0, 0, 0, 1, 0, 0, 1, 1, 0, -1, 0, 0, -1, -1, 0;
  Faces G(2, 3);
  G << 0, 1, 2, 0, 3, 4;
  EXPECT_NE(error_of(W, G).find("vertex 0 is non-manifold"), std::string::npos);
}

// Around a vertex whose faces are wound at random, the walk gives each face its winding relative to the first.
TEST(MeshTopology, FanWalkFindsRelativeWindings) {
  for (const bool closed : {true, false}) {
    const int k = 7;
    const int faces = closed ? k : k - 1;
    std::vector<int> slice(faces);
    for (int i = 0; i < faces; ++i) slice[i] = i;
    const std::vector<int> flip = {1, -1, -1, 1, -1, 1, 1};
    const auto [V, F] = fan(k, slice, flip, 0.3);
    const MeshTopology t = build_topology(V, F);
    FanWalk walk;
    ASSERT_EQ(walk(t, F, 0), static_cast<size_t>(faces));
    for (int i = 0; i < faces; ++i) EXPECT_EQ(walk.winding[i], flip[i] * flip[0]) << "face " << i;
  }
}

// A vertex of high valence (a disc triangulated as a fan, its faces in a shuffled order, some wound the other way):
// the walk around it and the edges through it read as around a small one, edges numbered in order of first
// appearance.
TEST(MeshTopology, AWideFanWalksAndNumbersItsEdgesLikeASmallOne) {
  const int n = 1500;
  std::vector<int> order(n), flip(n);
  for (int i = 0; i < n; ++i) order[i] = (i * 7919) % n, flip[i] = (i * 31) % 5 == 0 ? -1 : 1;  // 7919 is prime
  const auto [V, F] = fan(n, order, flip, 0.0);
  const MeshTopology t = build_topology(V, F);
  FanWalk walk;
  ASSERT_EQ(walk(t, F, 0), static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) ASSERT_EQ(walk.winding[i], flip[i] * flip[0]) << "face " << i;
  std::vector<std::array<int, 2>> first_seen;
  std::vector<int> seen(static_cast<size_t>(n + 1) * (n + 1), 0);
  for (int f = 0; f < n; ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = std::min(F(f, k), F(f, (k + 1) % 3)), b = std::max(F(f, k), F(f, (k + 1) % 3));
      if (!seen[a * (n + 1) + b]++) first_seen.push_back({a, b});
    }
  ASSERT_EQ(t.edges.rows(), static_cast<Eigen::Index>(first_seen.size()));
  for (size_t e = 0; e < first_seen.size(); ++e) {
    ASSERT_EQ(t.edges(e, 0), first_seen[e][0]) << e;
    ASSERT_EQ(t.edges(e, 1), first_seen[e][1]) << e;
    ASSERT_EQ(t.edge_between(t.edges(e, 1), t.edges(e, 0)), static_cast<int>(e));
  }
}

TEST(MeshTopology, RejectsUnusedVertex) {
  const auto mesh = test_meshes::grid(1, 1);
  Vertices V(mesh.V.rows() + 1, 3);
  V << mesh.V, Eigen::RowVector3d(5, 5, 5);
  EXPECT_NE(error_of(V, mesh.F).find("vertex 4 is not used by any face"), std::string::npos);
}

TEST(MeshTopology, KRing) {
  const auto mesh = test_meshes::grid(6, 6);
  const auto t = build_topology(mesh.V, mesh.F);
  const int centre = 3 * 7 + 3;
  EXPECT_EQ(k_ring(t, {centre}, 0).size(), 1u);
  EXPECT_EQ(k_ring(t, {centre}, 1).size(), 7u);  // valence 6 on this grid
  EXPECT_EQ(k_ring(t, {centre}, 2).size(), 19u);
}

// The CSR rows read like the per-vertex vectors they replace: incident faces in increasing order, sorted 1-rings,
// and edges numbered in order of first appearance in F.
TEST(MeshTopology, CsrRowsMatchAPerVertexReference) {
  auto mesh = test_meshes::icosphere(2);
  const auto t = build_topology(mesh.V, mesh.F);
  std::vector<std::vector<int>> faces(t.num_vertices), neighbours(t.num_vertices);
  std::vector<std::array<int, 2>> first_seen;
  for (int f = 0; f < t.num_faces; ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = mesh.F(f, k), b = mesh.F(f, (k + 1) % 3);
      faces[a].push_back(f);
      const std::array<int, 2> edge = {std::min(a, b), std::max(a, b)};
      if (std::find(first_seen.begin(), first_seen.end(), edge) == first_seen.end()) {
        first_seen.push_back(edge);
        neighbours[a].push_back(b);
        neighbours[b].push_back(a);
      }
    }
  ASSERT_EQ(t.edges.rows(), static_cast<Eigen::Index>(first_seen.size()));
  for (size_t e = 0; e < first_seen.size(); ++e) {
    EXPECT_EQ(t.edges(e, 0), first_seen[e][0]);
    EXPECT_EQ(t.edges(e, 1), first_seen[e][1]);
  }
  ASSERT_EQ(t.vertex_faces.size(), static_cast<size_t>(t.num_vertices));
  for (int v = 0; v < t.num_vertices; ++v) {
    std::sort(neighbours[v].begin(), neighbours[v].end());
    const IndexRange row = t.vertex_faces[v];
    EXPECT_EQ(std::vector<int>(row.begin(), row.end()), faces[v]) << "vertex " << v;
    EXPECT_EQ(std::vector<int>(t.vertex_neighbors[v].begin(), t.vertex_neighbors[v].end()), neighbours[v]);
    ASSERT_FALSE(row.empty());
    EXPECT_EQ(row.size(), faces[v].size());
    EXPECT_EQ(row[0], row.front());
    EXPECT_EQ(row[row.size() - 1], row.back());
    size_t count = 0;
    for (int f : row) EXPECT_EQ(f, faces[v][count++]);
  }
  for (Eigen::Index e = 0; e < t.edges.rows(); ++e) EXPECT_EQ(t.edge_between(t.edges(e, 1), t.edges(e, 0)), e);
}
