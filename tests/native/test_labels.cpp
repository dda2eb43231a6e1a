#include <gtest/gtest.h>

#include "segrefine/labels.h"
#include "test_meshes.h"

using namespace segrefine;

TEST(Labels, VertexTakesTheLabelOfMostArea) {
  const auto m = test_meshes::grid(2, 1);  // 6 vertices, 4 faces
  const auto t = build_topology(m.V, m.F);
  IntVector faces(4);
  faces << 0, 0, 1, 1;  // left square 0, right square 1
  const IntVector v = vertex_labels_from_faces(m.V, m.F, t, faces);
  EXPECT_EQ(v(0), 0);
  EXPECT_EQ(v(2), 1);
  // Middle column: vertex 1 touches faces 0 (label 0) and 2, 3 (label 1) - more area in 1.
  EXPECT_EQ(v(1), 1);
}

TEST(Labels, FaceAreaMajorityFollowsTheZeroSet) {
  Faces F(1, 3);
  F << 0, 1, 2;
  IntVector phases(3);
  phases << 0, 1, 1;
  // phi_0 - phi_1 is linear: d = -1 at corner 0, d = 3 at corners 1 and 2 -> phase 0 holds (1/4)^2 of the area.
  const double d_values[3] = {-1, 3, 3};
  const IntVector small = face_labels_from_phases(F, phases, [&](int v, int p) { return p == 0 ? d_values[v] : 0.0; });
  EXPECT_EQ(small(0), 1);
  const double e_values[3] = {-3, 0.5, 0.5};  // phase 0 covers (6/7)^2 = 73% of the face
  const IntVector large = face_labels_from_phases(F, phases, [&](int v, int p) { return p == 0 ? e_values[v] : 0.0; });
  EXPECT_EQ(large(0), 0);
}

TEST(Labels, ComponentsCountDisconnectedParts) {
  const auto m = test_meshes::grid(6, 1);
  const auto t = build_topology(m.V, m.F);
  IntVector v = IntVector::Zero(t.num_vertices);
  for (int i : {0, 7, 5, 6, 12, 13}) v(i) = 1;  // columns 0 and 5..6 in both rows
  std::vector<int> count;
  label_components(t, v, count);
  EXPECT_EQ(count[1], 2);
  EXPECT_EQ(count[0], 1);
}
