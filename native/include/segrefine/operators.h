// The paper's surface gradient and divergence operators (Section 5, Eq. 6-10), assembled once per mesh.
#pragma once

#include <vector>

#include "segrefine/local_fit.h"

namespace segrefine {

// gradient  3#V by #V: (gradient * f) rows are x0, y0, z0, x1, ... the surface gradient of f at each vertex.
SparseMatrix gradient_operator(const std::vector<LocalFit>& fits);

// divergence  #V by 3#V: (divergence * X) is the surface divergence of a tangent field X given as x0, y0, z0, x1, ...
// Each neighbour's vector is first rotated by R^i, which takes its normal (flipped to agree with the centre's, so no
// global orientation is needed) onto the centre's normal (Eq. 10).
SparseMatrix divergence_operator(const std::vector<LocalFit>& fits, const std::vector<Vec3>& normals);

// Everything the flow needs from the geometry, built once.
struct DifferentialOperators {
  MeshTopology topology;
  std::vector<Vec3> normals;
  std::vector<LocalFit> fits;
  SparseMatrix gradient;
  SparseMatrix divergence;
};

// Validates (V, F) (see build_topology) and builds the operators. The fits keep everything but their gradient
// weights, which are released once assembled into `gradient` and `divergence`.
DifferentialOperators build_operators(const Vertices& V, const Faces& F, const FitOptions& options = {});

}  // namespace segrefine
