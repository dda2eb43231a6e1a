// The concavity indicator g of Eq. 5 (minima rule): low on concave creases, 1 elsewhere.
#pragma once

#include "segrefine/operators.h"

namespace segrefine {

// Per-face orientation that makes every component consistently wound and, where the component is closed, outward
// (positive signed volume; numerical note 3). Entry f is +1 to keep face f's winding, -1 to flip it.
// Throws std::invalid_argument naming an edge when a component is non-orientable (Moebius strip, Klein bottle):
// concavity is undefined there.
std::vector<int> outward_face_orientation(const Vertices& V, const Faces& F, const MeshTopology& topology);

// Minimal principal curvature per vertex w.r.t. outward normals: negative in concave regions (a crease where two
// cylinders meet), positive everywhere on a sphere. Smoothed by `smoothing_iterations` passes of 1-ring averaging,
// since raw fitted curvature is noisy and noise must not attract the curves.
Vector min_curvature(const Vertices& V, const Faces& F, const DifferentialOperators& ops, int smoothing_iterations = 2);

struct ConcavityOptions {
  double gamma = 0.0;     // Eq. 5 scale; 0 = automatic (see concavity_indicator)
  double exponent = 2.0;  // n of Eq. 5 (the paper uses 2)
  int smoothing_iterations = 2;
};

// g = 1 / (1 + (|K| / gamma)^n) with K = min(k_min, 0) (convex regions do not attract).
// Automatic gamma (scale-free: a uniformly scaled mesh gives the same g): the median of |K| over the concave
// vertices weighted by |K| dA (half of the mesh's concavity lies below it; near-flat vertices weigh nothing), but
// at least 1 / (average radius of the mesh), so a shape without creases is not attracted by its own noise.
// `gamma_used` receives the value.
Vector concavity_indicator(const Vertices& V, const Faces& F, const DifferentialOperators& ops,
                           const ConcavityOptions& options, double* gamma_used = nullptr);

}  // namespace segrefine
