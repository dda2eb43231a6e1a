// Local frames and least-squares fits of the paper's Section 5.1 (Eq. 7-8), shared by the gradient, divergence and
// curvature. Everything here is independent of the mesh's global orientation.
#pragma once

#include <functional>
#include <memory>
#include <vector>

#include "segrefine/mesh_topology.h"

namespace segrefine {

// Which fit a vertex got (numerical note 2): the quadratic fit needs 6 well-conditioned points, so a vertex of low
// valence or on the boundary grows its support to the 2-ring, and falls back to the linear fit if that is still
// ill-conditioned.
enum class FitKind : int { Quadratic = 0, QuadraticTwoRing = 1, Linear = 2, LinearTwoRing = 3 };

struct LocalFit {
  IndexRange support;  // vertex ids; support[0] is the centre vertex (a view into the LocalFits holding this fit)
  FitKind kind = FitKind::Quadratic;
  Vec3 normal, t1, t2;  // frame: normal from the fan of faces, t1/t2 span the tangent plane
  // Principal curvatures of the fitted geometry with respect to `normal`, positive where the surface bends away
  // from the normal (a sphere is positive with outward normals). Zero for linear fits.
  double k_min = 0.0, k_max = 0.0;
};

// The fits of all vertices, read like a const std::vector<LocalFit>. The supports of all fits live in one CSR
// array, shared by copies of this object so that every fit's support view stays valid.
class LocalFits {
 public:
  LocalFits() = default;
  LocalFits(std::vector<LocalFit> fits, std::shared_ptr<const Adjacency> supports)
      : fits_(std::move(fits)), supports_(std::move(supports)) {}
  size_t size() const { return fits_.size(); }
  const LocalFit& operator[](size_t v) const { return fits_[v]; }
  std::vector<LocalFit>::const_iterator begin() const { return fits_.begin(); }
  std::vector<LocalFit>::const_iterator end() const { return fits_.end(); }

 private:
  std::vector<LocalFit> fits_;
  std::shared_ptr<const Adjacency> supports_;
};

// Gradient weights of one fit, 3 by #support: grad_M f(centre) = weights * f(support) (Eq. 6-7 with E, F, G of the
// fitted surface).
using GradientWeights = Eigen::Ref<const Eigen::Matrix3Xd>;

// Receives every vertex's fit and gradient weights, in vertex order. Both are valid during the call only (the
// weights are never stored: the operators are assembled from them on the fly).
using GradientSink = std::function<void(int vertex, const LocalFit& fit, const GradientWeights& weights)>;

// Options of the fits.
struct FitOptions {
  // A fit whose scaled design matrix has a larger condition number is rejected (next support or linear fit).
  double max_condition = 1e4;
};

// Unit vertex normals: area-weighted face normals, with each vertex's fan oriented consistently by walking it
// (so a locally inconsistent winding does not cancel normals). The sign follows the winding of the vertex's first
// face; callers needing orientation-free results must not depend on it.
std::vector<Vec3> vertex_normals(const Vertices& V, const Faces& F, const MeshTopology& topology);

// The fit at every vertex. The gradient weights are computed only when `gradient_sink` is given.
LocalFits local_fits(const Vertices& V, const MeshTopology& topology, const std::vector<Vec3>& normals,
                     const FitOptions& options = {}, const GradientSink& gradient_sink = {});

// Total support size of local_fits, to reserve storage: an upper bound unless an interior vertex with at least 6
// points in its 1-ring has an ill-conditioned quadratic fit there.
size_t expected_support_total(const Vertices& V, const MeshTopology& topology);

}  // namespace segrefine
