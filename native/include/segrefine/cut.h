// Cutting a mesh along curves on its surface: the refined boundaries (refine.h) become mesh edges, and every face of
// the result lies in one segment. Independent of the flow: the input is a mesh, curves as zero_level_set.h describes
// them (points on edges, junctions inside faces), and the labels of the vertices.
#pragma once

#include <array>
#include <vector>

#include "segrefine/types.h"
#include "segrefine/zero_level_set.h"

namespace segrefine {

struct CutOptions {
  // Snapping distance d = snap_tolerance x the diagonal of V's bounding box (the scale of build_topology's
  // zero-area floor, 1e-14 diagonal^2). The rule, applied to each curve point in this order:
  //  1. a point inside a face (a junction) closer than d to two of its sides moves to their common corner; closer
  //     than d to one side, it moves onto that side (its barycentric coordinate there set to 0, the other two
  //     rescaled) and is then an edge point, shared with the face across;
  //  2. an edge point closer than d to an end of its edge moves to that end (a vertex);
  //  3. the remaining points of one edge, sorted along it, form clusters in which consecutive points are closer than
  //     d; each cluster becomes one point at its mean t. Points inside one face closer than d to a cluster's first
  //     point join that cluster (at the mean barycentric coordinates).
  // So new vertices are at least d from each other and from the vertices along an edge, and inner points at least
  // d from their face's sides: a new triangle has area at least about d^2 sin(theta) / 2, theta the smallest angle
  // of its parent face, above build_topology's floor unless the parent has an angle below about a degree (at the
  // default). A point moves by less than d (rule 3: by less than its cluster's extent), so areas match the
  // unsnapped curves' to about d times an edge length per snapped point.
  double snap_tolerance = 1e-6;
};

// Where a vertex of the cut mesh comes from. Every vertex is sum_k weights[k] * V[vertices[k]] of the input mesh, so
// any per-vertex attribute interpolates the same way (interpolate_vertex_values).
enum class VertexOrigin {
  Vertex = 0,  // an input vertex (index): vertices (v, v, v), weights (1, 0, 0)
  Edge = 1,    // a point of edge `index` at t: vertices (edges(e, 0), edges(e, 1), edges(e, 1)), weights (1-t, t, 0)
  Face = 2,    // a point inside face `index`: vertices F(f, :), weights its barycentric coordinates
};

using Barycentrics = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;
using VertexTriples = Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor>;

struct CutResult {
  // The cut mesh. Vertices 0 .. #V-1 are the input's, in order (a vertex a curve passes through stays one vertex:
  // the cut is topological, no geometry is duplicated); then the new points on edges (by edge, then t), then the
  // points inside faces (by face). Faces not touched by a curve keep their corners; every face keeps its parent's
  // winding.
  Vertices V;
  Faces F;
  IntVector face_labels;   // #F' the label of the segment each face lies in (vertex_labels' values)
  IntVector face_parents;  // #F' the input face each face lies in
  // #F' * 3 rows: row 3 f + k holds the barycentric coordinates of corner k of face f in its parent face (with
  // respect to the parent's corners 0, 1, 2), for per-corner data (interpolate_corner_values).
  Barycentrics corner_barycentric;
  // Per vertex of the cut mesh (#V' rows): its origin (kind, index into vertices, edges or faces) and the input
  // vertices and weights that reproduce it.
  std::vector<VertexOrigin> origin_kind;
  IntVector origin_index;
  VertexTriples origin_vertices;
  Barycentrics origin_weights;
  // The edges of the cut mesh along the curves that separate two labels (vertex ids, smaller first, sorted): the
  // parts' boundaries inside the mesh, e.g. UV seams.
  Eigen::Matrix<int, Eigen::Dynamic, 2, Eigen::RowMajor> curve_edges;
  int snapped_points = 0;                   // curve points the snapping rule moved (to a corner, a side, or a cluster)
  int input_vertices = 0, input_faces = 0;  // #V and #F of the input (the interpolators' row counts)
};

// Cuts the mesh along the curves.
//   V, F            a valid mesh (build_topology's checks)
//   curves          curve points on edges (edge, edge_t; face and barycentric are ignored) or inside faces
//                   (edge = -1, face, barycentric); consecutive points, and the last and first of a closed curve,
//                   must lie on a common face (a segment between two points of one edge runs along it). Curves may
//                   share points (junctions, points on edges). label_a and label_b are used only to label a region
//                   that holds no input vertex (from its neighbour across the curve).
//   vertex_labels   #V the label of each vertex (refine's vertex_labels: the phase of the refined level set there)
// Each curve point on an edge splits that edge (one new vertex shared by both faces: no T-junctions), points inside
// faces split the face, and every face a curve reaches is re-triangulated (cut_triangulate.h, no Steiner points).
// The regions between curves are the connected sets of new faces not separated by a curve edge; a region's label is
// the label of the input vertices inside it (not on a curve). With refine's output this is the refined level set's
// partition: a face piece lies where that label's phase is smallest, and the parts' areas are that level set's
// segment areas (up to snapping). A region thinner than the tolerance collapses: its pieces vanish (a slit left
// where a sliver collapsed is dropped, and a vertex a curve point was snapped to does not vote), so a segment that
// only covered such slivers (e.g. a vertex whose level set region is a point) is absent from the result.
// Throws std::invalid_argument for invalid meshes, labels, points (edge or face out of range, t outside [0, 1],
// barycentric coordinates that are not a point of the face), consecutive points on no common face, curves that cross
// inside a face or end inside the mesh, and curves that do not separate the labels (two vertices of different labels
// in one region, or a region whose label cannot be inferred).
CutResult cut_mesh(const Vertices& V, const Faces& F, const std::vector<Curve>& curves, const IntVector& vertex_labels,
                   const CutOptions& options = {});

// Per-vertex values (#V by k, any channels: positions, weights, colours) on the cut mesh's vertices (#V' by k).
Eigen::MatrixXd interpolate_vertex_values(const CutResult& cut, const Eigen::MatrixXd& values);

// Per-corner values (3 #F by k, row 3 f + j for corner j of input face f, e.g. UVs with seams) on the cut mesh's
// corners (3 #F' by k), interpolated inside each parent face: values split at a corner stay split.
Eigen::MatrixXd interpolate_corner_values(const CutResult& cut, const Eigen::MatrixXd& corner_values);

// One segment of a mesh (the cut mesh: V, F, face_labels of a CutResult) as a mesh of its own: its faces, and the
// vertices they use (numbered in order of first use). A vertex on a curve belongs to every part it bounds, so parts
// share no vertex ids; a vertex where the part pinches (its faces around it form several fans, e.g. where two curves
// pass through one vertex) becomes one vertex per fan, so every part is a manifold mesh (build_topology accepts it).
struct MeshPart {
  Vertices V;
  Faces F;
  IntVector vertices;  // #V_part the cut mesh's vertex behind each part vertex (repeated at a pinch)
  IntVector faces;     // #F_part the cut mesh's face behind each part face
};
MeshPart extract_part(const Vertices& V, const Faces& F, const IntVector& face_labels, int label);

}  // namespace segrefine
