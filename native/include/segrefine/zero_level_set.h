// Zero level set of a multi-phase level-set representation as a network of polylines through faces (numerical notes
// 8 and 12). Intrinsic first (face, edge, barycentric coordinates), positions second, as libigl's isolines_intrinsic.
#pragma once

#include <functional>
#include <vector>

#include "segrefine/mesh_topology.h"

namespace segrefine {

// A point of the zero set, on an edge or inside a face (a junction; in refine()'s result also a point where a curve
// crosses an edge of its working mesh inside an input face: working_mesh.h).
struct CurvePoint {
  int face = -1;      // a face holding the point; for an edge point, topology.edge_faces(edge, 0)
  Vec3 barycentric;   // coordinates in `face` with respect to F(face, 0), F(face, 1), F(face, 2)
  int edge = -1;      // the edge the point lies on, -1 for a point inside a face
  double edge_t = 0;  // position along edges(edge, 0) -> edges(edge, 1), in [0, 1]; 0 for a junction
  Vec3 xyz;           // the position, (1 - edge_t) V[edges(edge, 0)] + edge_t V[edges(edge, 1)] on an edge
};

// A maximal polyline of the boundary between two phases: between junctions and/or mesh-boundary points, or a closed
// loop (its first point is not repeated at the end). An end at a junction is that junction's point.
struct Curve {
  std::vector<CurvePoint> points;  // at least 2 distinct points (3 when closed), no consecutive duplicates
  bool closed = false;
  int label_a = 0, label_b = 0;  // the phases on either side, label_a < label_b
};

struct ZeroLevelSet {
  std::vector<Curve> curves;          // ordered by the smallest edge id each crosses
  std::vector<CurvePoint> junctions;  // triple points, one per face whose corners carry three phases, by face id
};

// Extracts the boundaries between phases.
//   V, F, t        the mesh and build_topology(V, F)
//   vertex_labels  #V phase of each vertex (>= 0, or -1 for unlabelled, which is a phase of its own)
//   phi            phi(v, label): that phase's level-set value at vertex v, negative inside; a vertex's own phase has
//                  the smallest value there. Called only at the ends of edges whose labels differ (and for the three
//                  phases of a junction face), so a sparse per-vertex store is enough.
// On an edge whose ends carry phases a != b the boundary point is where phi_a = phi_b: the zero of the linear
// interpolation of phi_a - phi_b along the edge (clamped into it). A face whose corners carry three phases holds a
// junction where phi_a = phi_b = phi_c for the linear interpolants over the face, solved in barycentric coordinates
// and clamped into the face (negative coordinates set to 0, then normalised; the centroid if the system is singular),
// joined to the three edge points.
//   vertices       optional: a set holding every vertex that has a neighbour of another label (e.g. the narrow
//                  bands); only edges at these vertices are examined. nullptr = all edges.
// Cost: O(#E) label comparisons (O(#vertices log) with `vertices`) plus O(curve length log) work.
ZeroLevelSet extract_zero_level_set(const Vertices& V, const Faces& F, const MeshTopology& t,
                                    const IntVector& vertex_labels, const std::function<double(int, int)>& phi,
                                    const std::vector<int>* vertices = nullptr);

// Total length of the polyline (including the closing segment of a closed curve).
double curve_length(const Curve& curve);

}  // namespace segrefine
