// Automatic initial segmentation with CGAL's Shape Diameter Function (Shapira, Shamir, Cohen-Or 2008), the method
// of the Princeton benchmark's "ShapeDiam" entry.
#pragma once

#include "segrefine/types.h"

namespace segrefine {

// V  #V by 3 positions; F  #F by 3 triangles, consistently oriented (CGAL builds a halfedge mesh from them).
// clusters: number of SDF clusters (CGAL's number_of_clusters, default 5); segments are their connected components,
// so there are usually more segments than clusters. smoothing_lambda in [0, 1]: weight of the graph-cut smoothness
// term (CGAL's default 0.26; the benchmark's CGAL_SDF_k5_l0.26 files were made with these defaults).
// Returns #F segment ids 0..s-1 in face order. Deterministic. Throws std::invalid_argument for bad parameters or a
// face CGAL cannot add (out-of-range or repeated indices, non-manifold edges, inconsistent orientation).
IntVector segment_sdf(const Vertices& V, const Faces& F, int clusters = 5, double smoothing_lambda = 0.26);

}  // namespace segrefine
