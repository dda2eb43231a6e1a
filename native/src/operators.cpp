#include "segrefine/operators.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <numeric>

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

// Positions of `support` in increasing vertex order: rows are filled in CSR order directly (no triplets, no
// transposed copy), which halves the assembly's peak memory.
std::vector<int> column_order(const std::vector<int>& support) {
  std::vector<int> order(support.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return support[a] < support[b]; });
  return order;
}

size_t total_support(const std::vector<LocalFit>& fits) {
  size_t count = 0;
  for (const auto& fit : fits) count += fit.support.size();
  return count;
}

}  // namespace

SparseMatrix gradient_operator(const std::vector<LocalFit>& fits) {
  const int n = static_cast<int>(fits.size());
  SparseMatrix G(3 * n, n);
  G.reserve(static_cast<Eigen::Index>(3 * total_support(fits)));
  for (int v = 0; v < n; ++v) {
    const auto& fit = fits[v];
    const std::vector<int> order = column_order(fit.support);
    for (int c = 0; c < 3; ++c) {
      G.startVec(3 * v + c);
      for (int j : order) G.insertBack(3 * v + c, fit.support[j]) = fit.gradient(c, j);
    }
  }
  G.finalize();
  return G;
}

SparseMatrix divergence_operator(const std::vector<LocalFit>& fits, const std::vector<Vec3>& normals) {
  const int n = static_cast<int>(fits.size());
  SparseMatrix D(n, 3 * n);
  D.reserve(static_cast<Eigen::Index>(3 * total_support(fits)));
  for (int v = 0; v < n; ++v) {
    const auto& fit = fits[v];
    D.startVec(v);
    for (int j : column_order(fit.support)) {
      const int w = fit.support[j];
      const Vec3 nw = normals[w].dot(fit.normal) >= 0 ? normals[w] : Vec3(-normals[w]);
      const Eigen::Matrix3d R = rotation_between(nw, fit.normal);
      const Vec3 column = fit.gradient.col(j);
      // d/du of the u-component plus d/dv of the v-component of the rotated field (Eq. 9-10).
      const Eigen::RowVector3d coeff =
          column.dot(fit.t1) * fit.t1.transpose() * R + column.dot(fit.t2) * fit.t2.transpose() * R;
      for (int c = 0; c < 3; ++c) D.insertBack(v, 3 * w + c) = coeff(c);
    }
  }
  D.finalize();
  return D;
}
DifferentialOperators build_operators(const Vertices& V, const Faces& F, const FitOptions& options) {
  DifferentialOperators ops;
  ops.topology = build_topology(V, F);
  ops.normals = vertex_normals(V, F, ops.topology);
  ops.fits = local_fits(V, ops.topology, ops.normals, options);
  ops.gradient = gradient_operator(ops.fits);
  ops.divergence = divergence_operator(ops.fits, ops.normals);
  // The per-fit weights now live in the two matrices: drop the copies (about 200 bytes per vertex).
  for (auto& fit : ops.fits) fit.gradient.resize(3, 0);
  return ops;
}

}  // namespace segrefine
