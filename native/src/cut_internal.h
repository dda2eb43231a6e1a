// The stages of cut_mesh (cut.h), one file each: the snapping rule turns the curve points into the nodes of a curve
// network (cut_snap.cpp), consecutive nodes are joined by pieces (cut_pieces.cpp), the nodes still on a piece become
// vertices and every face they reach is re-triangulated (cut_faces.cpp), and the faces are grouped into labelled
// regions (cut_regions.cpp).
#pragma once

#include <array>
#include <numeric>
#include <string>
#include <tuple>
#include <vector>

#include "segrefine/cut.h"
#include "segrefine/mesh_topology.h"

namespace segrefine {
namespace cut_detail {

// A point of the curve network: an input vertex, or a new point on an edge or inside a face.
struct Node {
  VertexOrigin kind = VertexOrigin::Vertex;
  int index = -1;
  double t = 0;
  Vec3 barycentric = Vec3::Zero();
};

// A piece of curve between two nodes: inside a face, or along an edge.
struct Piece {
  int u = -1, w = -1;  // u < w
  int face = -1, edge = -1;
  int label_a = 0, label_b = 0;
  auto key() const { return std::make_tuple(u, w, face, edge); }
};

// Disjoint sets with path halving: the cut mesh's regions, a part's fans of corners.
struct UnionFind {
  std::vector<int> parent;
  explicit UnionFind(int n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int find(int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  }
  void unite(int a, int b) { parent[find(a)] = find(b); }
};

// How error messages name a curve point.
inline std::string point_name(size_t curve, size_t point) {
  return "curve " + std::to_string(curve) + " point " + std::to_string(point);
}

// The curves as a network of nodes joined by pieces.
struct CurveNetwork {
  std::vector<Node> nodes;          // input vertices (ids 0 .. #V-1), then edge nodes by edge and t, then face nodes
  std::vector<int> node_of;         // per curve point (numbered curve by curve), its node
  std::vector<size_t> curve_begin;  // curve c's points are curve_begin[c] .. curve_begin[c + 1] - 1
  int snapped = 0;                  // curve points the snapping rule moved
  std::vector<Piece> pieces;        // sorted by key, no repeats, none loose
  std::vector<int> degree;          // per node, the pieces ending at it
};

// The nodes, node_of, curve_begin and snapped of the network: rules 1 to 3 of the snapping rule (cut.h) at
// distance snap_distance.
CurveNetwork snap_curve_points(const Vertices& V, const Faces& F, const MeshTopology& t,
                               const std::vector<Curve>& curves, double snap_distance);

// The pieces between consecutive points of each curve, sorted, without repeats or pieces that snapping collapsed.
std::vector<Piece> curve_pieces(const Faces& F, const MeshTopology& t, const std::vector<Curve>& curves,
                                const CurveNetwork& net);

// Drops the pieces that end inside the mesh at a node no other piece reaches (slits left by collapsed slivers);
// returns each node's degree in the pieces left.
std::vector<int> prune_loose_pieces(const MeshTopology& t, const std::vector<Node>& nodes, std::vector<Piece>& pieces);

// The cut mesh's vertex ids (input vertices, then the nodes still on a piece), and as CSR ranges the kept edge nodes
// per edge (in t order), the face nodes and the face pieces per face.
struct KeptNodes {
  int input_vertices = 0, num_vertices = 0;  // #V, #V'
  std::vector<int> new_id;                   // per node, its vertex id, -1 if no piece reaches it
  std::vector<int> kept_nodes;               // per vertex id, its node
  std::vector<int> edge_begin, face_node_begin, face_piece_begin;
  std::vector<int> face_pieces;  // ids into the pieces, by face
  int first_face_node = 0;       // kept ids: edge nodes by edge, then face nodes by face from here
  // The kept ids along edge e from edges(e, 0) to edges(e, 1).
  std::vector<int> edge_chain(const MeshTopology& t, int e) const;
};
// Numbers the nodes of net still on a piece and indexes them.
KeptNodes keep_nodes(const MeshTopology& t, const CurveNetwork& net);

// result.V and the origins of its vertices.
void write_vertices(const Vertices& V, const Faces& F, const MeshTopology& t, const std::vector<Node>& nodes,
                    const KeptNodes& kept, CutResult& result);

// The cut mesh's faces: each with its parent face and its corners' barycentric coordinates there.
struct CutFaces {
  std::vector<std::array<int, 3>> faces;
  std::vector<int> parents;
  std::vector<std::array<Vec3, 3>> corner_barycentric;
};
// Faces no curve reaches copied, the others re-triangulated with their curve pieces.
CutFaces cut_faces(const Vertices& V, const Faces& F, const MeshTopology& t, const CurveNetwork& net,
                   const KeptNodes& kept);
// result.F, face_parents and corner_barycentric.
void write_faces(const CutFaces& cut, CutResult& result);

// result.face_labels (each region's label) and result.curve_edges (the curve edges between two labels).
void label_regions(const MeshTopology& t, const CurveNetwork& net, const KeptNodes& kept, const CutFaces& cut,
                   const IntVector& vertex_labels, CutResult& result);

}  // namespace cut_detail
}  // namespace segrefine
