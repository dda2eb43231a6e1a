// Mesh connectivity and input validation.
#pragma once

#include <array>
#include <cstddef>
#include <vector>

#include "segrefine/types.h"

namespace segrefine {

// Read-only view of a run of ids (one row of an Adjacency); reads like a const std::vector<int>.
class IndexRange {
 public:
  using value_type = int;
  using const_iterator = const int*;
  using iterator = const int*;

  IndexRange() = default;
  IndexRange(const int* begin, const int* end) : begin_(begin), end_(end) {}
  const int* begin() const { return begin_; }
  const int* end() const { return end_; }
  size_t size() const { return static_cast<size_t>(end_ - begin_); }
  bool empty() const { return begin_ == end_; }
  int operator[](size_t i) const { return begin_[i]; }
  int front() const { return *begin_; }
  int back() const { return end_[-1]; }

 private:
  const int* begin_ = nullptr;
  const int* end_ = nullptr;
};

// Rows of ids in compressed (CSR) form: row i is indices[offsets[i] .. offsets[i + 1]). Two arrays for the whole
// mesh instead of one heap block per vertex (about 4 times smaller, and no allocation per row).
struct Adjacency {
  std::vector<int> offsets = {0};  // #rows + 1
  std::vector<int> indices;

  size_t size() const { return offsets.size() - 1; }
  IndexRange operator[](size_t i) const { return {indices.data() + offsets[i], indices.data() + offsets[i + 1]}; }
};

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
  Adjacency vertex_faces;      // incident faces of each vertex, increasing
  Adjacency vertex_neighbors;  // 1-ring vertices, increasing
  std::vector<char> is_boundary_vertex;

  // Edge id joining a and b, or -1.
  int edge_between(int a, int b) const;
};

// Checks V and F and builds the connectivity. Throws std::invalid_argument naming the offending face or vertex for:
// an empty mesh, NaN/Inf coordinates, out-of-range or repeated indices, zero-area faces, edges with more than two
// faces, and vertices whose faces do not form a single fan. Unreferenced vertices are rejected too (no geometry to
// fit there). Meshes with boundary are valid.
MeshTopology build_topology(const Vertices& V, const Faces& F);

// Walks the faces around a vertex across its edges (storage reused across vertices).
struct FanWalk {
  // Walks v's faces from vertex_faces[v][0]; returns how many were reached (all of them iff they form one fan).
  size_t operator()(const MeshTopology& topology, const Faces& F, int v);
  // winding[i]: the winding of face vertex_faces[v][i] relative to the first face's (+1 same, -1 opposite; 0 if not
  // reached), as seen across the edges walked.
  std::vector<int> winding;
  std::vector<int> queue;                     // scratch
  std::vector<std::array<int, 2>> corners;    // scratch: face i runs v -> corners[i][0] -> corners[i][1] -> v
  std::vector<std::array<int, 2>> by_corner;  // scratch: (corner, face i), sorted, for a wide fan
};

// Mean length of the edges of t (the scale "one ring" stands for in tolerances and widths).
double mean_edge_length(const Vertices& V, const MeshTopology& t);

// Vertices within k edge hops of the seeds (seeds included), sorted.
std::vector<int> k_ring(const MeshTopology& topology, const std::vector<int>& seeds, int k);

}  // namespace segrefine
