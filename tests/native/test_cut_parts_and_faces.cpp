// The cut's two building blocks on hand-made input, apart from cut_mesh: extract_part at a pinched vertex and the
// triangulation of one subdivided face (cut_triangulate.h).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <set>
#include <stdexcept>
#include <utility>

#include "segrefine/cut.h"
#include "segrefine/cut_triangulate.h"
#include "segrefine/mesh_topology.h"

using namespace segrefine;

namespace {

using Edge = std::pair<int, int>;
Edge edge_key(int a, int b) { return {std::min(a, b), std::max(a, b)}; }

}  // namespace

TEST(Cut, APartPinchedAtAVertexGetsOneVertexPerFan) {
  // Two triangles of one label that touch only at vertex 0 (as where two curves pass through one vertex): the part
  // has vertex 0 twice, so it is a manifold mesh.
  Vertices V(5, 3);
  V << 0, 0, 0, 1, 0, 0, 1, 1, 0, -1, 0, 0, -1, -1, 0;
  Faces F(2, 3);
  F << 0, 1, 2, 0, 3, 4;
  const MeshPart part = extract_part(V, F, IntVector::Zero(2), 0);
  EXPECT_EQ(part.V.rows(), 6);
  EXPECT_EQ((part.vertices.array() == 0).count(), 2);
  EXPECT_NO_THROW(build_topology(part.V, part.F));
  for (Eigen::Index f = 0; f < 2; ++f)
    for (int k = 0; k < 3; ++k) EXPECT_EQ(part.vertices[part.F(f, k)], F(part.faces[f], k));
}

TEST(CutTriangulate, ChordsAndAJunctionGiveTrianglesCoveringTheFace) {
  // Unit right triangle, a point on each side and a junction inside joined to all three.
  SubdividedTriangle tri;
  tri.points = {{0, 0}, {1, 0}, {0, 1}, {0.5, 0}, {0.5, 0.5}, {0, 0.5}, {0.3, 0.3}};
  tri.sides = {0b101, 0b011, 0b110, 0b001, 0b010, 0b100, 0};
  tri.boundary = {0, 3, 1, 4, 2, 5};
  tri.constraints = {{3, 6}, {4, 6}, {5, 6}};
  const auto triangles = triangulate_subdivided_triangle(tri);
  double area = 0;
  std::set<Edge> edges;
  auto orient = [&](const std::array<int, 3>& t) {
    const auto &a = tri.points[t[0]], &b = tri.points[t[1]], &c = tri.points[t[2]];
    return (b - a).x() * (c - a).y() - (b - a).y() * (c - a).x();
  };
  for (const auto& t : triangles) {
    EXPECT_GT(orient(t), 1e-3) << "counter-clockwise and not degenerate";
    EXPECT_EQ(tri.sides[t[0]] & tri.sides[t[1]] & tri.sides[t[2]], 0);
    area += orient(t) / 2;
    for (int k = 0; k < 3; ++k) edges.insert(edge_key(t[k], t[(k + 1) % 3]));
  }
  EXPECT_NEAR(area, 0.5, 1e-15);
  EXPECT_EQ(triangles.size(), 6u);  // 6 points on the boundary, 1 inside: 6 + 2 * 1 - 2
  for (const auto& c : tri.constraints) EXPECT_TRUE(edges.count(edge_key(c[0], c[1])));
  // A slit (a curve ending inside) is refused.
  tri.constraints = {{3, 6}};
  EXPECT_THROW(triangulate_subdivided_triangle(tri), std::invalid_argument);
}
