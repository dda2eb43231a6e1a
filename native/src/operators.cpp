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

// Positions of `support` in increasing vertex order (reusing `order`): rows are written in CSR order directly.
void column_order(const IndexRange& support, std::vector<int>& order) {
  order.resize(support.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return support[a] < support[b]; });
}

// Rows 3v .. 3v+2 of W_grad.
void append_gradient_rows(SparseMatrix& G, int v, const LocalFit& fit, const GradientWeights& weights,
                          const std::vector<int>& order) {
  for (int c = 0; c < 3; ++c) {
    G.startVec(3 * v + c);
    for (int j : order) G.insertBack(3 * v + c, fit.support[j]) = weights(c, j);
  }
}

// Row v of W_div.
void append_divergence_row(SparseMatrix& D, int v, const LocalFit& fit, const GradientWeights& weights,
                           const std::vector<Vec3>& normals, const std::vector<int>& order) {
  D.startVec(v);
  for (int j : order) {
    const int w = fit.support[j];
    const Vec3 nw = normals[w].dot(fit.normal) >= 0 ? normals[w] : Vec3(-normals[w]);
    const Eigen::Matrix3d R = rotation_between(nw, fit.normal);
    const Vec3 column = weights.col(j);
    // d/du of the u-component plus d/dv of the v-component of the rotated field (Eq. 9-10).
    const Eigen::RowVector3d coeff =
        column.dot(fit.t1) * fit.t1.transpose() * R + column.dot(fit.t2) * fit.t2.transpose() * R;
    for (int c = 0; c < 3; ++c) D.insertBack(v, 3 * w + c) = coeff(c);
  }
}

}  // namespace

DifferentialOperators build_operators(const Vertices& V, const Faces& F, const FitOptions& options,
                                      const OperatorOptions& which) {
  DifferentialOperators ops;
  ops.topology = build_topology(V, F);
  ops.normals = vertex_normals(V, F, ops.topology);
  if (!which.gradient && !which.divergence) {
    ops.fits = local_fits(V, ops.topology, ops.normals, options);
    return ops;
  }
  const int n = ops.topology.num_vertices;
  // Reserved once from the supports' expected size: filling never reallocates in the common case.
  const auto entries = static_cast<Eigen::Index>(3 * expected_support_total(V, ops.topology));
  if (which.gradient) {
    ops.gradient.resize(3 * n, n);
    ops.gradient.reserve(entries);
  }
  if (which.divergence) {
    ops.divergence.resize(n, 3 * n);
    ops.divergence.reserve(entries);
  }
  std::vector<int> order;
  const GradientSink assemble = [&](int v, const LocalFit& fit, const GradientWeights& weights) {
    column_order(fit.support, order);
    if (which.gradient) append_gradient_rows(ops.gradient, v, fit, weights, order);
    if (which.divergence) append_divergence_row(ops.divergence, v, fit, weights, ops.normals, order);
  };
  ops.fits = local_fits(V, ops.topology, ops.normals, options, assemble);
  if (which.gradient) ops.gradient.finalize();
  if (which.divergence) ops.divergence.finalize();
  return ops;
}

}  // namespace segrefine
