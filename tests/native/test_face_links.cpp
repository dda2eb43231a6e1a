// face_links (face_links.h): the weight of the links a straight line cuts is the line's length, whatever its
// direction, on regular and jittered grids; the links of a degenerate face stay finite.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "segrefine/face_links.h"
#include "test_meshes.h"

using namespace segrefine;

namespace {

// The weight of the links between faces on either side of the line through (0.5, 0.5) at `angle`, over the links
// whose faces' centroids both lie within `radius` of that point (a chord of length 2 radius).
double cut_weight(const test_meshes::Mesh& m, double angle, double radius, double offset) {
  const MeshTopology t = build_topology(m.V, m.F);
  const Eigen::Vector2d normal(-std::sin(angle), std::cos(angle));
  std::vector<Eigen::Vector2d> c(t.num_faces);
  for (int f = 0; f < t.num_faces; ++f)
    c[f] = ((m.V.row(m.F(f, 0)) + m.V.row(m.F(f, 1)) + m.V.row(m.F(f, 2))) / 3.0).head<2>().transpose() -
           Eigen::Vector2d(0.5, 0.5);
  std::vector<std::vector<FaceLink>> views(t.num_faces);
  for (int f = 0; f < t.num_faces; ++f) face_links(m.V, m.F, t, f, 1.0 / 120, views[f]);
  double total = 0;
  for (int f = 0; f < t.num_faces; ++f)
    for (const FaceLink& l : views[f]) {
      const int q = l.face;
      if (q < f || c[f].norm() > radius || c[q].norm() > radius) continue;
      if ((c[f].dot(normal) > offset) == (c[q].dot(normal) > offset)) continue;
      double theirs = 0;
      for (const FaceLink& back : views[q])
        if (back.face == f) theirs = back.weight;
      total += 0.5 * (l.weight + theirs) / 120;
    }
  return total;
}

}  // namespace

TEST(FaceLinks, CutWeightIsTheLengthInEveryDirection) {
  // A staircase of edges on this grid (right triangles) measures the diagonal at up to sqrt(2) its length.
  test_meshes::Mesh regular = test_meshes::grid(120, 120);
  test_meshes::Mesh jittered = test_meshes::grid(120, 120);
  test_meshes::jitter_grid(jittered, 120, 120, 0.3, 7);
  const double radius = 0.4;
  for (const test_meshes::Mesh* m : {&regular, &jittered})
    for (int degrees = 0; degrees < 180; degrees += 15) {
      double w = 0;
      for (int k = 0; k < 8; ++k) w += cut_weight(*m, degrees * M_PI / 180, radius, k / 8.0 / 120) / 8;
      EXPECT_NEAR(w / (2 * radius), 1.0, 0.06) << degrees << " degrees";
    }
}

TEST(FaceLinks, LinksOfANearlyDegenerateFaceStayFinite) {
  test_meshes::Mesh m = test_meshes::grid(4, 4);
  m.V.row(12) = m.V.row(13);  // the faces around an edge collapsed to 1e-12: centroids all but coincide
  m.V(12, 0) -= 1e-12;
  const MeshTopology t = build_topology(m.V, m.F);
  std::vector<FaceLink> links;
  for (int f = 0; f < t.num_faces; ++f) {
    face_links(m.V, m.F, t, f, 0.25, links);
    EXPECT_FALSE(links.empty());
    for (const FaceLink& l : links) EXPECT_TRUE(std::isfinite(l.weight) && l.weight >= 0) << f;
  }
}

TEST(FaceLinks, AWideFanHasLinearlyManyLinks) {
  // A disc triangulated as a fan of n faces around its centre: linking every pair of faces at the centre would give
  // each face n - 1 links, n^2 over the fan.
  const int n = 1000;
  test_meshes::Mesh m;
  m.V.resize(n + 1, 3);
  m.V.row(0) << 0, 0, 0;
  for (int i = 0; i < n; ++i) m.V.row(i + 1) << std::cos(2 * M_PI * i / n), std::sin(2 * M_PI * i / n), 0;
  m.F.resize(n, 3);
  for (int i = 0; i < n; ++i) m.F.row(i) << 0, 1 + i, 1 + (i + 1) % n;
  const MeshTopology t = build_topology(m.V, m.F);
  std::vector<FaceLink> links;
  for (int f = 0; f < n; ++f) {
    face_links(m.V, m.F, t, f, 0.01, links);
    EXPECT_LE(links.size(), 4u) << f;  // the two faces on either side across its spokes
    for (const FaceLink& l : links) EXPECT_TRUE(std::isfinite(l.weight) && l.weight > 0) << f;
  }
}
