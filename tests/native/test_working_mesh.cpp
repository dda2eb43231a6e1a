// The working mesh of a coarse input: long edges split on the same surface, conforming, consistently wound, each
// face inside its parent; labels carried there and back; and when a mesh is coarse for its segments.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "segrefine/boundary_search.h"
#include "segrefine/working_mesh.h"
#include "test_meshes.h"

using namespace segrefine;

namespace {

// A cube of side 2, two triangles per side.
test_meshes::Mesh cube() {
  test_meshes::Mesh m;
  m.V.resize(8, 3);
  for (int i = 0; i < 8; ++i) m.V.row(i) << (i & 4 ? 1 : -1), (i & 2 ? 1 : -1), (i & 1 ? 1 : -1);
  const int quads[6][4] = {{0, 1, 3, 2}, {4, 6, 7, 5}, {0, 4, 5, 1}, {2, 3, 7, 6}, {0, 2, 6, 4}, {1, 5, 7, 3}};
  m.F.resize(12, 3);
  for (int q = 0; q < 6; ++q) {
    m.F.row(2 * q) << quads[q][0], quads[q][1], quads[q][2];
    m.F.row(2 * q + 1) << quads[q][0], quads[q][2], quads[q][3];
  }
  return m;
}

Vec3 normal(const Vertices& V, const Faces& F, Eigen::Index f) {
  const Vec3 p0 = V.row(F(f, 0)), p1 = V.row(F(f, 1)), p2 = V.row(F(f, 2));
  return (p1 - p0).cross(p2 - p0);
}

IntVector sides() {
  IntVector labels(12);
  for (int f = 0; f < 12; ++f) labels(f) = f / 2;
  return labels;
}

}  // namespace

TEST(WorkingMesh, SplitsLongEdgesOnTheSameSurface) {
  const auto m = cube();
  const double max_edge = 0.3;
  const auto w = split_long_edges(m.V, m.F, max_edge);
  ASSERT_TRUE(w.has_value());
  EXPECT_EQ(w->V.topRows(8), m.V) << "the input's vertices keep their ids";
  const MeshTopology t = build_topology(w->V, w->F);  // conforming: a closed edge-manifold mesh again
  for (Eigen::Index e = 0; e < t.edges.rows(); ++e) {
    EXPECT_LE((w->V.row(t.edges(e, 0)) - w->V.row(t.edges(e, 1))).norm(), max_edge + 1e-12);
    EXPECT_GE(t.edge_faces(e, 1), 0);
  }
  Vector area = Vector::Zero(12);
  for (Eigen::Index f = 0; f < w->F.rows(); ++f) {
    const int p = w->parent(f);
    area(p) += 0.5 * normal(w->V, w->F, f).norm();
    EXPECT_GT(normal(w->V, w->F, f).dot(normal(m.V, m.F, p)), 0) << "wound as its parent";
    for (int k = 0; k < 3; ++k) {
      const Eigen::RowVector3d b = w->corner_barycentric[f].row(k);
      const Vec3 at = b(0) * m.V.row(m.F(p, 0)) + b(1) * m.V.row(m.F(p, 1)) + b(2) * m.V.row(m.F(p, 2));
      EXPECT_LT((at - Vec3(w->V.row(w->F(f, k)))).norm(), 1e-12) << "corners at their barycentric coordinates";
      EXPECT_GE(b.minCoeff(), 0);
    }
  }
  for (int p = 0; p < 12; ++p) EXPECT_NEAR(area(p), 2.0, 1e-12) << "each face's children cover it";
  EXPECT_EQ(input_face_labels(*w, 12, working_face_labels(*w, sides())), sides());
}

TEST(WorkingMesh, AFanOfThousandsOfThinFacesIsLeftAsItIs) {
  // A disc filled by a fan of 4000 faces: each split of its spokes takes a ring of 8000 faces.
  const int n = 4000;
  test_meshes::Mesh m;
  m.V.resize(n + 1, 3);
  m.V.row(0).setZero();
  for (int i = 0; i < n; ++i) m.V.row(i + 1) << std::cos(2 * M_PI * i / n), std::sin(2 * M_PI * i / n), 0;
  m.F.resize(n, 3);
  for (int i = 0; i < n; ++i) m.F.row(i) << 0, 1 + i, 1 + (i + 1) % n;
  EXPECT_FALSE(split_long_edges(m.V, m.F, 0.05).has_value());
}

TEST(WorkingMesh, ACubesSidesAreTooCoarseForTheirLevelSets) {
  const auto m = cube();
  const MeshTopology t = build_topology(m.V, m.F);
  SearchOptions options;
  EXPECT_TRUE(too_coarse_for_segments(m.V, m.F, t, sides(), options)) << "no side owns a vertex";
  // Split finely enough for the scale-free vanishing depth (0.06 sqrt(24)), the sides are deep enough.
  const auto w = split_long_edges(m.V, m.F, 0.06 * std::sqrt(24.0) / kVanishingDepthRings);
  ASSERT_TRUE(w.has_value());
  EXPECT_FALSE(
      too_coarse_for_segments(w->V, w->F, build_topology(w->V, w->F), working_face_labels(*w, sides()), options));
  // On a 40 x 40 grid the 3-edge floor still decides (3 h = 0.085 against 0.06), but a speck of one face is small
  // (it may vanish) and the rest is deep: the grid is fine enough.
  const auto g = test_meshes::grid(40, 40);
  IntVector speck = IntVector::Zero(g.F.rows());
  speck(g.F.rows() / 2 + 7) = 1;
  EXPECT_FALSE(too_coarse_for_segments(g.V, g.F, build_topology(g.V, g.F), speck, options));
}
