// Princeton Segmentation Benchmark metrics (Chen, Golovinskiy, Funkhouser, "A Benchmark for 3D Mesh Segmentation",
// SIGGRAPH 2009), as ../shared/data/psb/README.md defines them. All are dissimilarities: 0 for identical
// segmentations, lower is better. tests/python/test_metrics_reference.py checks them against the benchmark's
// original program.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "segrefine/types.h"

namespace segrefine {

// Scores of segmentation A against segmentation B (the reference; "S1" = A and "S2" = B in the README).
struct SegmentationScores {
  // Cut Discrepancy: mean edge-path distance from each cut vertex of one segmentation to the nearest cut vertex of
  // the other, over both directions, divided by avgRadius (area-weighted mean distance of face centroids to the
  // area-weighted centroid). NaN with cd_defined = false when either has no cut, or a cut vertex cannot reach the
  // other's cut along mesh edges (separate components).
  double cd;
  double hd;  // Hamming distance (rm + rf) / 2
  double rm;  // missing rate: area of B's segments outside their best-overlapping A segment, over the total area
  double rf;  // false-alarm rate: the same with A and B exchanged
  double ri;  // 1 - Rand Index: 2 D / (#F - 1)^2, D = face pairs together in exactly one (the benchmark's scaling)
  double gce_f, lce_f;  // global / local consistency errors, regions measured by face count
  double gce_a, lce_a;  // the same with regions measured by area, still averaged over faces
  bool cd_defined;
};

// V  #V by 3 positions; F  #F by 3 triangles; labels_a, labels_b  #F face labels (any integers >= -1).
// Labels are segment ids only (their values do not matter); -1 ("unlabelled") counts as one more segment, and
// faces of one label that are not connected still form one segment. A cut vertex is a vertex of an edge whose
// incident faces do not all carry the same label (mesh boundary edges are never cuts).
// Runs in O(#F log #F + labels_a * labels_b). Throws std::invalid_argument on mismatched sizes, out-of-range indices
// or labels below -1.
SegmentationScores evaluate_segmentation(const Vertices& V, const Faces& F, const IntVector& labels_a,
                                         const IntVector& labels_b);

// The scores under the benchmark's names, in its files' column order: CD, GCEf, LCEf, GCEa, LCEa, HD, Rm, Rf, RI.
std::vector<std::pair<std::string, double>> named_scores(const SegmentationScores& scores);

}  // namespace segrefine
