// Fixed concrete types shared by the whole core (no per-argument templates).
#pragma once

#include <Eigen/Core>
#include <Eigen/SparseCore>

namespace segrefine {

// V  #V by 3 vertex positions (row-major, so numpy (n,3) float64 arrays map without copies).
using Vertices = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;
// F  #F by 3 vertex indices of triangles.
using Faces = Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor>;
using Vector = Eigen::VectorXd;
using IntVector = Eigen::VectorXi;
using Vec3 = Eigen::Vector3d;
// Row-major so a product over a subset of rows (the narrow band) touches only those rows.
using SparseMatrix = Eigen::SparseMatrix<double, Eigen::RowMajor, int>;

}  // namespace segrefine
