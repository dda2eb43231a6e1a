// The global step of the refinement energy (docs/design.md, "Refinement energy"): every boundary between two
// labelled segments is moved to the minimum of
//   J(S) = integral of g along the boundary  +  lambda * integral over S xor S0 of fidelity_density(g)
// among the segmentations S that differ from the input S0 only inside the search tube around that boundary, by a
// minimum cut of the tube's faces whose links measure the boundary's length whatever its direction (face_links.h;
// g where a link is cut: the mean over the corners its two faces share). It looks on both sides of the boundary at
// once, so a boundary placed a few rings into a limb finds the crease at its root as well as one placed on the body.
// The level-set flow then polishes the result through faces under the same energy and the same tube
// (FlowOptions::fidelity, FlowOptions::free_vertices).
#pragma once

#include <optional>
#include <vector>

#include "segrefine/mesh_topology.h"

namespace segrefine {

struct SearchOptions {
  // Tube half-width around the boundary between segments a and b, as a fraction of sqrt(min(area a, area b)):
  // scale-free and resolution-free, and below the inradius of a disc-shaped segment (0.3 sqrt(pi r^2) = 0.53 r), so
  // the search alone never makes a round segment vanish. At least kMinimumTubeRings mean edge lengths. 0 = no search
  // and no tube (the paper's flow).
  double width = 0.3;
  // lambda of J, as a fraction of 1 / (tube half-width): a crease whose g is below 1 - fidelity is reached from
  // anywhere in the tube; with nothing to snap to, a boundary stays where it is (a move costs area, not length).
  // Unset: refine() takes automatic_fidelity(criterion) (refine.h).
  std::optional<double> fidelity;
  // The size below which a segment may vanish: a tube stops kCoreRings mean edge lengths short of a segment's depth
  // (the largest distance of its vertices from its boundary), so the segment keeps a core, unless it is no deeper
  // than vanishing_depth times sqrt(the mesh's area) (scale-free: 6% of a unit sphere's 3.5) or
  // kVanishingDepthRings mean edges, the larger. On the PSB subset, against 3 edges alone (vanishing_depth 0, which
  // keeps CGAL's slivers of over-segmentation), it improves CD on the SDF, VSA, other-side displaced and unchanged
  // human inputs and leaves the displaced one as it is (docs/evaluation.md).
  double vanishing_depth = 0.06;
};

// The density of J's area term: half of it uniform, half following g. The search's face costs and the flow's
// fidelity speed take the same density, so the two stages minimise one energy: with two densities (a uniform cost in
// the search, g in the flow) a boundary in a rounded crease, g alike across a valley many edges wide, drifts from the
// searched cut toward the flow's own balance for thousands of steps. The uniform half holds a boundary that
// lies where g is low anyway; the half in g lets a crease hold a front against the fidelity, so the flow reaches
// the bottom of a crease that a mesh rounds over a few edges (docs/design.md, "Refinement energy").
constexpr double kFidelityShareOfG = 0.5;
inline double fidelity_density(double g) { return (1 - kFidelityShareOfG) + kFidelityShareOfG * g; }

constexpr double kMinimumTubeRings = 2.0;
constexpr double kVanishingDepthRings = 3.0;
constexpr double kCoreRings = 2.0;

struct SearchResult {
  IntVector face_labels;            // #F labels after the search (the input's where nothing moved)
  std::vector<char> free_vertices;  // #V: the flow may move their phase (in some tube, or outside the cores)
  Vector fidelity_rate;             // #V lambda of the tube the vertex lies in or whose segment it is in (the largest)
  int tubes = 0;                    // labelled boundaries searched
  int sweeps = 0;                   // passes over the moves until no face changed (at most kMaxSearchSweeps)
  double vanishing_depth = 0;       // the depth (mesh units) a segment may have and still vanish
};

constexpr int kMaxSearchSweeps = 20;

// Whether the mesh is too coarse for its segments: its mean edge is longer than a third of the scale-free
// vanishing depth (vanishing_depth * sqrt(area)), and a labelled segment whose vertices lie less than kCoreRings
// mean edges from its boundary (too shallow for a core at this resolution) has a face whose centroid lies further
// than that depth from it: it would vanish for the mesh's resolution, not for its size (a cube's side, a
// cylinder's cap filled from its rim: no vertex of their own). A strip one face wide is thin at any resolution.
bool too_coarse_for_segments(const Vertices& V, const Faces& F, const MeshTopology& t, const IntVector& face_labels,
                             const SearchOptions& options);

// face_labels: #F, -1 = unlabelled. Boundaries with the unlabelled region are neither searched nor confined (the
// balloon force decides where labelled segments go there). g: #V indicator in [0, 1]. confine_flow false: the flow
// may move every vertex of a labelled segment outside its core (kCoreRings short of its depth), not only those in a
// tube; the search stays in its tubes either way (refine.h, flow_confined_to_tubes).
SearchResult search_boundaries(const Vertices& V, const Faces& F, const MeshTopology& t, const IntVector& face_labels,
                               const Vector& g, const SearchOptions& options, bool confine_flow = true);

}  // namespace segrefine
