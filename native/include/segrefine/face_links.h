// The links of the boundary search's graph (faces as nodes) with Cauchy-Crofton weights: each face is linked to
// every face sharing a vertex with it, and a link's weight is chosen so that the total weight of the links a curve
// cuts approximates the curve's length whatever its direction (Boykov and Kolmogorov, "Computing geodesics and
// minimal surfaces via graph cuts", ICCV 2003). Links across edges alone measure a boundary as its staircase of
// edges, up to 2/sqrt(3) longer than the curve and exact along rings of edges: docs/design.md, "Refinement energy".
#pragma once

#include <vector>

#include "segrefine/mesh_topology.h"

namespace segrefine {

struct FaceLink {
  int face = -1;
  float weight = 0;  // this end's share, in units of h: the link's weight is the mean of its two ends' shares
};

// The links of face f as seen from f, one per face sharing a vertex with it (at most kMaxFanLinks per corner): A_f dphi
// / (2 |c_q - c_f|), with dphi the angle of the tangent directions to the neighbours' centroids that each neighbour
// stands for (half the gaps to its angular neighbours, each gap at most a quarter turn so that a face on the mesh's
// boundary does not weigh its border links for the missing half-plane). Weights are in units of h (the mesh's mean edge
// length: single precision holds them at any scale); centroids closer than kMinLinkDistance h (a degenerate face's
// neighbours) count as that far apart. A face of zero area has links of zero weight.
void face_links(const Vertices& V, const Faces& F, const MeshTopology& t, int f, double h,
                std::vector<FaceLink>& links);

constexpr double kMinLinkDistance = 1e-3;
// At a corner with more faces than this, f is linked only to those of its faces within two steps across edges: a
// fan of n faces would otherwise have n^2 links (a disc triangulated as a fan around its centre). Regular meshes
// have 6 faces at a vertex; the PSB subset's largest fan has 47.
constexpr size_t kMaxFanLinks = 16;

}  // namespace segrefine
