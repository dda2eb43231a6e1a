// The paper's surface gradient and divergence operators (Section 5, Eq. 6-10), assembled once per mesh.
#pragma once

#include <vector>

#include "segrefine/local_fit.h"

namespace segrefine {

// Which global operators build_operators assembles. The fits' curvatures (k_min, k_max, normal, frame, kind) are
// always computed; each skipped matrix saves about 280 bytes per vertex, and with both skipped the fits' gradient
// weights are not computed at all (the curvature criterion needs neither matrix).
struct OperatorOptions {
  bool gradient = true;    // DifferentialOperators::gradient; left empty (0 by 0) when false
  bool divergence = true;  // DifferentialOperators::divergence; left empty (0 by 0) when false
};

// Everything the flow needs from the geometry, built once.
struct DifferentialOperators {
  MeshTopology topology;
  std::vector<Vec3> normals;
  LocalFits fits;
  // gradient  3#V by #V: (gradient * f) rows are x0, y0, z0, x1, ... the surface gradient of f at each vertex.
  SparseMatrix gradient;
  // divergence  #V by 3#V: (divergence * X) is the surface divergence of a tangent field X given as x0, y0, z0,
  // x1, ... Each neighbour's vector is first rotated by R^i, which takes its normal (flipped to agree with the
  // centre's, so no global orientation is needed) onto the centre's normal (Eq. 10).
  SparseMatrix divergence;
};

// Validates (V, F) (see build_topology), fits every vertex and assembles the operators `which` asks for, row by row
// as the fits come (the per-fit gradient weights are never stored).
DifferentialOperators build_operators(const Vertices& V, const Faces& F, const FitOptions& options = {},
                                      const OperatorOptions& which = {});

}  // namespace segrefine
