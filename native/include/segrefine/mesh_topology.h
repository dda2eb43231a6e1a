// Mesh connectivity and input validation.
#pragma once

#include <array>
#include <vector>

#include "segrefine/types.h"

namespace segrefine {

// Connectivity of a validated edge-manifold triangle mesh. Face winding may be inconsistent (Moebius strip,
// Klein bottle): nothing here depends on a global orientation.
struct MeshTopology {
  int num_vertices = 0;
  int num_faces = 0;
  // edges  #E by 2 vertex ids, edges(e,0) < edges(e,1)
  Eigen::Matrix<int, Eigen::Dynamic, 2, Eigen::RowMajor> edges;
  // edge_faces  #E by 2 incident faces; column 1 is -1 on a boundary edge
  Eigen::Matrix<int, Eigen::Dynamic, 2, Eigen::RowMajor> edge_faces;
  // face_edges  #F by 3; face_edges(f,k) is the edge from F(f,k) to F(f,(k+1)%3)
  Faces face_edges;
  std::vector<std::vector<int>> vertex_faces;      // incident faces of each vertex
  std::vector<std::vector<int>> vertex_neighbors;  // 1-ring vertices, sorted
  std::vector<char> is_boundary_vertex;

  // Edge id joining a and b, or -1.
  int edge_between(int a, int b) const;
};

// Checks V and F and builds the connectivity. Throws std::invalid_argument naming the offending face or vertex for:
// an empty mesh, NaN/Inf coordinates, out-of-range or repeated indices, zero-area faces, edges with more than two
// faces, and vertices whose faces do not form a single fan. Unreferenced vertices are rejected too (no geometry to
// fit there). Meshes with boundary are valid.
MeshTopology build_topology(const Vertices& V, const Faces& F);

// Vertices within k edge hops of the seeds (seeds included), sorted.
std::vector<int> k_ring(const MeshTopology& topology, const std::vector<int>& seeds, int k);

}  // namespace segrefine
