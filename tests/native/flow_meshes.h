// Shapes and segmentations for the flow and refinement tests.
#pragma once

#include <Eigen/Geometry>
#include <cmath>
#include <functional>
#include <vector>

#include "test_meshes.h"

namespace flow_meshes {

using segrefine::IntVector;
using segrefine::Vec3;

// Open tube of revolution around z: the profile (radius(s), z(s)) for s in [0, 1], `rings` rings of `around`
// vertices. Wound so that face normals point away from the axis.
inline test_meshes::Mesh revolution(int around, int rings, const std::function<Eigen::Vector2d(double)>& profile) {
  auto mesh = test_meshes::parametric(around, rings, true, false, false, [&](double s, double t) {
    const Eigen::Vector2d rz = profile(t);
    return Vec3(rz(0) * std::cos(2 * M_PI * s), rz(0) * std::sin(2 * M_PI * s), rz(1));
  });
  const Vec3 a = mesh.V.row(mesh.F(0, 0)), b = mesh.V.row(mesh.F(0, 1)), c = mesh.V.row(mesh.F(0, 2));
  const Vec3 centre = (a + b + c) / 3;
  const Vec3 radial(centre.x(), centre.y(), 0);
  if ((b - a).cross(c - a).dot(radial) < 0) mesh.F.col(1).swap(mesh.F.col(2));
  return mesh;
}

inline Vec3 centroid(const test_meshes::Mesh& m, int f) {
  return (Vec3(m.V.row(m.F(f, 0))) + Vec3(m.V.row(m.F(f, 1))) + Vec3(m.V.row(m.F(f, 2)))) / 3;
}

// Face labels from a predicate on face centroids.
inline IntVector label_faces(const test_meshes::Mesh& m, const std::function<int(const Vec3&)>& label) {
  IntVector labels(m.F.rows());
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) labels(f) = label(centroid(m, f));
  return labels;
}

}  // namespace flow_meshes
