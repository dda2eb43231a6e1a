// Fast marching on triangle meshes (Kimmel and Sethian 1998): unsigned geodesic distances from seed vertices or
// from the zero level set of a piecewise-linear function (reinitialisation, numerical note 7).
#pragma once

#include <cmath>
#include <memory>
#include <utility>
#include <vector>

#include "segrefine/mesh_topology.h"

namespace segrefine {

// One face f around a vertex v, as the march reads it when v is accepted (in the order of t.vertex_faces[v]).
struct FanFace {
  double v0, v1, e01;  // squared lengths |v o0|^2, |v o1|^2, |o0 o1|^2
  int o0, o1;          // the other corners of f, in face order
  int across;          // the face across the edge o0 o1 if it may be obtuse at its corner there, else -1
};

// Scratch memory reused across calls so that a narrow-band march costs O(band log band), not O(#V). Sized on first
// use; every call leaves it in its initial state (only the entries it touched are reset). It also keeps a table of
// the faces around each vertex with their squared edge lengths (40 bytes a face corner), each vertex's entries
// filled when a march first accepts it, and reset when V, F or t is another object: a mesh edited in place needs
// a fresh workspace.
struct FastMarchingWorkspace {
  std::vector<char> state;                    // #V per-vertex marching state (far / fixed seed / tentative / accepted)
  std::vector<std::pair<double, int>> heap;   // (tentative distance, vertex), a binary min-heap, one entry a vertex
  std::vector<int> heap_slot;                 // #V, position in heap of each vertex in it (stale elsewhere)
  std::vector<std::pair<int, double>> seeds;  // distance_to_zero_set's seeds, unsorted (the march keeps the smallest)
  // One entry per entry of t.vertex_faces: the march reads a vertex's faces from one run of memory instead of
  // gathering F, V, face_edges and edge_faces rows from all over the mesh.
  std::unique_ptr<FanFace[]> fan;
  std::vector<char> fan_built;      // #V: the vertex's entries of fan are filled
  const Vertices* fan_V = nullptr;  // the mesh the table was built from
  const Faces* fan_F = nullptr;
  const MeshTopology* fan_t = nullptr;
};

// Distances from seed vertices by fast marching.
//   V       #V by 3 vertex positions
//   F       #F by 3 triangles
//   t       build_topology(V, F)
//   seeds   (vertex, initial distance >= 0) pairs; a vertex listed twice keeps the smaller distance. Seed distances
//           are kept as given (never lowered by the march), so exact seeds stay exact.
//   max_distance  the march stops at this distance: farther vertices get +INFINITY
//   active  optional #V mask: vertices with active[v] == 0 are never reached (+INFINITY) and the march does not pass
//           through them; nullptr = all vertices
// Returns #V unsigned distances, +INFINITY where not reached.
// A triangle update fits the plane wave through the two known corners (Kimmel-Sethian); when its characteristic does
// not reach the new vertex through the known edge, the update is along the edges (Dijkstra) instead. Distances are
// first order in the edge length (point sources are not resolved within a ring or two; converging fronts are
// slightly underestimated).
// A triangle obtuse at the new vertex is split by unfolding neighbouring faces until a vertex in its acute sector is
// found (Kimmel and Sethian, Section 4), so obtuse meshes are not biased by the edge fallback (up to about 155
// degrees; beyond, some directions are overestimated by up to 30%). Never below the true distance on a planar mesh
// in the tests.
Vector fast_marching(const Vertices& V, const Faces& F, const MeshTopology& t,
                     const std::vector<std::pair<int, double>>& seeds, double max_distance = INFINITY,
                     const std::vector<char>* active = nullptr);

// Narrow-band form of fast_marching, with no O(#V) work per call after the first with a mesh (which sizes the
// workspace, O(#V) without touching the fan table's pages).
//   distance   #V, +INFINITY on entry at every vertex the march may reach (e.g. a vector reused after resetting the
//              previous call's touched entries); on return holds the distances of the touched vertices
//   touched    on return, the vertices given a finite distance, in the order they were accepted (cleared first)
//   workspace  scratch reused across calls
void fast_marching(const Vertices& V, const Faces& F, const MeshTopology& t,
                   const std::vector<std::pair<int, double>>& seeds, double max_distance,
                   const std::vector<char>* active, Vector& distance, std::vector<int>& touched,
                   FastMarchingWorkspace& workspace);

// Seeds for the distance to the zero level set of the piecewise-linear function phi, exact inside every crossed face
// (numerical note 7). In a face whose corners take both signs (or with an edge where phi == 0 at both ends) the zero
// set is a segment; each corner with phi != 0 gets |phi| / |grad phi| of the face's linear phi, its Euclidean
// distance in the face's plane to the line carrying that segment, the minimum over its crossed faces; vertices with
// phi == 0 get 0. The line rather than the segment: the two differ only where the foot of the perpendicular falls
// outside the segment, and there the segment's endpoint distance would slide the crossing of sign(phi) * distance
// along the edge (by up to 5% of the edge on a regular grid, at every reinitialisation), while the line keeps it
// exactly where one face decides both ends of the edge, and so everywhere for a phi linear over a planar mesh.
//   phi    #V values
//   faces  the faces to examine (e.g. those of the narrow band); nullptr = all faces
// Returns (vertex, distance) pairs, one per seeded vertex, sorted by vertex.
std::vector<std::pair<int, double>> zero_set_seeds(const Vertices& V, const Faces& F, const Vector& phi,
                                                   const std::vector<int>* faces = nullptr);

// Unsigned distance to the zero level set of phi: zero_set_seeds, then fast_marching outward from them. The seeded
// values are kept as they are, so the march cannot move the zero set of sign(phi) * distance.
//   phi, max_distance, active  as above; returns #V distances, +INFINITY where not reached
Vector distance_to_zero_set(const Vertices& V, const Faces& F, const MeshTopology& t, const Vector& phi,
                            double max_distance = INFINITY, const std::vector<char>* active = nullptr);

// Narrow-band form of distance_to_zero_set: faces limits where crossings are searched (nullptr = all faces);
// distance, touched and workspace as in the narrow-band fast_marching.
void distance_to_zero_set(const Vertices& V, const Faces& F, const MeshTopology& t, const Vector& phi,
                          const std::vector<int>* faces, double max_distance, const std::vector<char>* active,
                          Vector& distance, std::vector<int>& touched, FastMarchingWorkspace& workspace);

}  // namespace segrefine
