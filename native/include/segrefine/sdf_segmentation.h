// Automatic initial segmentation with CGAL's Shape Diameter Function (Shapira, Shamir, Cohen-Or 2008), the method
// of the Princeton benchmark's "ShapeDiam" entry.
#pragma once

#include "segrefine/types.h"

namespace segrefine {

// The most SDF clusters segment_sdf accepts: CGAL's graph cut runs one expansion per cluster and cycle, so a count
// in the thousands takes minutes on a mesh of 100K faces; segmentations use a handful (CGAL's default 5).
constexpr int kMaxSdfClusters = 50;

// V  #V by 3 positions; F  #F by 3 triangles, consistently oriented (CGAL builds a halfedge mesh from them).
// clusters: number of SDF clusters (CGAL's number_of_clusters, default 5), 1..kMaxSdfClusters; segments are their
// connected components, so there are usually more segments than clusters. CGAL's k-means needs as many distinct
// values as clusters (it loops forever otherwise), so the count used is min(clusters, the number of distinct SDF
// values after CGAL's log normalisation), written to *clusters_used when given: a regular tetrahedron has one.
// smoothing_lambda in [0, 1]: weight of the graph-cut smoothness term (CGAL's default 0.26; the benchmark's
// CGAL_SDF_k5_l0.26 files were made with these defaults).
// Returns #F segment ids 0..s-1 in face order. Deterministic. Throws std::invalid_argument, before CGAL runs, for
// bad parameters, a non-finite coordinate, out-of-range or repeated indices, a face CGAL cannot add (non-manifold
// edge or inconsistent orientation), an open mesh (an edge with one face: the SDF casts rays into the inside, and
// CGAL crashes on boundaries) or a face of zero area (its normal, the ray direction, is undefined).
IntVector segment_sdf(const Vertices& V, const Faces& F, int clusters = 5, double smoothing_lambda = 0.26,
                      int* clusters_used = nullptr);

}  // namespace segrefine
