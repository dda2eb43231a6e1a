#include "segrefine/operators.h"

#include <Eigen/Geometry>

namespace segrefine {
namespace {

// Rotation taking unit a onto unit b, for a.b > 0 (Rodrigues).
Eigen::Matrix3d rotation_between(const Vec3& a, const Vec3& b) {
  const Vec3 axis = a.cross(b);
  const double c = a.dot(b);
  Eigen::Matrix3d K;
  K << 0, -axis.z(), axis.y(), axis.z(), 0, -axis.x(), -axis.y(), axis.x(), 0;
  return Eigen::Matrix3d::Identity() + K + K * K / (1 + c);
}

}  // namespace

SparseMatrix gradient_operator(const std::vector<LocalFit>& fits) {
  const int n = static_cast<int>(fits.size());
  std::vector<Eigen::Triplet<double>> triplets;
  size_t count = 0;
  for (const auto& fit : fits) count += 3 * fit.support.size();
  triplets.reserve(count);
  for (int v = 0; v < n; ++v) {
    const auto& fit = fits[v];
    for (size_t j = 0; j < fit.support.size(); ++j)
      for (int c = 0; c < 3; ++c) triplets.emplace_back(3 * v + c, fit.support[j], fit.gradient(c, j));
  }
  SparseMatrix G(3 * n, n);
  G.setFromTriplets(triplets.begin(), triplets.end());
  return G;
}

SparseMatrix divergence_operator(const std::vector<LocalFit>& fits, const std::vector<Vec3>& normals) {
  const int n = static_cast<int>(fits.size());
  std::vector<Eigen::Triplet<double>> triplets;
  size_t count = 0;
  for (const auto& fit : fits) count += 3 * fit.support.size();
  triplets.reserve(count);
  for (int v = 0; v < n; ++v) {
    const auto& fit = fits[v];
    for (size_t j = 0; j < fit.support.size(); ++j) {
      const int w = fit.support[j];
      const Vec3 nw = normals[w].dot(fit.normal) >= 0 ? normals[w] : Vec3(-normals[w]);
      const Eigen::Matrix3d R = rotation_between(nw, fit.normal);
      const Vec3 column = fit.gradient.col(j);
      // d/du of the u-component plus d/dv of the v-component of the rotated field (Eq. 9-10).
      const Eigen::RowVector3d coeff =
          column.dot(fit.t1) * fit.t1.transpose() * R + column.dot(fit.t2) * fit.t2.transpose() * R;
      for (int c = 0; c < 3; ++c) triplets.emplace_back(v, 3 * w + c, coeff(c));
    }
  }
  SparseMatrix D(n, 3 * n);
  D.setFromTriplets(triplets.begin(), triplets.end());
  return D;
}

DifferentialOperators build_operators(const Vertices& V, const Faces& F, const FitOptions& options) {
  DifferentialOperators ops;
  ops.topology = build_topology(V, F);
  ops.normals = vertex_normals(V, F, ops.topology);
  ops.fits = local_fits(V, ops.topology, ops.normals, options);
  ops.gradient = gradient_operator(ops.fits);
  ops.divergence = divergence_operator(ops.fits, ops.normals);
  return ops;
}

}  // namespace segrefine
