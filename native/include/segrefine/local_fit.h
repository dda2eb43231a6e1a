// Local frames and least-squares fits of the paper's Section 5.1 (Eq. 7-8), shared by the gradient, divergence and
// curvature. Everything here is independent of the mesh's global orientation.
#pragma once

#include <vector>

#include "segrefine/mesh_topology.h"

namespace segrefine {

// Which fit a vertex got (DESIGN.md note 2): the quadratic fit needs 6 well-conditioned points, so a vertex of low
// valence or on the boundary grows its support to the 2-ring, and falls back to the linear fit if that is still
// ill-conditioned.
enum class FitKind : int { Quadratic = 0, QuadraticTwoRing = 1, Linear = 2, LinearTwoRing = 3 };

struct LocalFit {
  std::vector<int> support;  // vertex ids; support[0] is the centre vertex
  FitKind kind = FitKind::Quadratic;
  double condition = 1.0;  // 2-norm condition number of the (radius-scaled) design matrix
  Vec3 normal, t1, t2;     // frame: normal from the fan of faces, t1/t2 span the tangent plane
  // gradient  3 by #support: grad_M f(centre) = gradient * f(support) (Eq. 6-7 with E, F, G of the fitted surface)
  Eigen::Matrix<double, 3, Eigen::Dynamic> gradient;
  // Principal curvatures of the fitted geometry with respect to `normal`, positive where the surface bends away
  // from the normal (a sphere is positive with outward normals). Zero for linear fits.
  double k_min = 0.0, k_max = 0.0;
};

// Options of the fits.
struct FitOptions {
  // A fit whose scaled design matrix has a larger condition number is rejected (next support or linear fit).
  double max_condition = 1e4;
};

// Unit vertex normals: area-weighted face normals, with each vertex's fan oriented consistently by walking it
// (so a locally inconsistent winding does not cancel normals). The sign follows the winding of the vertex's first
// face; callers needing orientation-free results must not depend on it.
std::vector<Vec3> vertex_normals(const Vertices& V, const Faces& F, const MeshTopology& topology);

// The fit at every vertex.
std::vector<LocalFit> local_fits(const Vertices& V, const MeshTopology& topology,
                                 const std::vector<Vec3>& normals, const FitOptions& options = {});

}  // namespace segrefine
