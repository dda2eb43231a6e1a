// The pieces of the curve network: the straight segments between consecutive nodes of a curve, inside a common face
// or along a common edge, and the pruning of the loose ones that snapping leaves.
#include <algorithm>
#include <array>
#include <stdexcept>
#include <utility>

#include "cut_internal.h"

namespace segrefine {
namespace cut_detail {
namespace {

// Whether the node lies on edge e: one of its ends, or a point of it.
bool node_on_edge(const Node& node, int e, const MeshTopology& t) {
  if (node.kind == VertexOrigin::Vertex) return t.edges(e, 0) == node.index || t.edges(e, 1) == node.index;
  return node.kind == VertexOrigin::Edge && node.index == e;
}

// Whether the node lies on face f: a corner, a point of a side, or a point inside.
bool node_in_face(const Node& node, int f, const Faces& F, const MeshTopology& t) {
  switch (node.kind) {
    case VertexOrigin::Vertex:
      return F(f, 0) == node.index || F(f, 1) == node.index || F(f, 2) == node.index;
    case VertexOrigin::Edge:
      return t.edge_faces(node.index, 0) == f || t.edge_faces(node.index, 1) == f;
    case VertexOrigin::Face:
      return node.index == f;
  }
  return false;
}

// The piece between two nodes: along their common edge, else inside their common face; -1, -1 if there is none.
std::pair<int, int> piece_support(const Node& a, const Node& b, int ia, int ib, const Faces& F, const MeshTopology& t) {
  int edge = -1;
  if (a.kind == VertexOrigin::Edge)
    edge = a.index;
  else if (b.kind == VertexOrigin::Edge)
    edge = b.index;
  else if (a.kind == VertexOrigin::Vertex && b.kind == VertexOrigin::Vertex)
    edge = t.edge_between(ia, ib);
  if (edge >= 0 && node_on_edge(a, edge, t) && node_on_edge(b, edge, t)) return {-1, edge};
  auto try_faces = [&](auto faces) {
    for (int f : faces)
      if (f >= 0 && node_in_face(b, f, F, t)) return f;
    return -1;
  };
  int face = -1;
  if (a.kind == VertexOrigin::Vertex)
    face = try_faces(t.vertex_faces[a.index]);
  else if (a.kind == VertexOrigin::Edge)
    face = try_faces(std::array<int, 2>{t.edge_faces(a.index, 0), t.edge_faces(a.index, 1)});
  else
    face = try_faces(std::array<int, 1>{a.index});
  return {face, -1};
}

}  // namespace

std::vector<Piece> curve_pieces(const Faces& F, const MeshTopology& t, const std::vector<Curve>& curves,
                                const CurveNetwork& net) {
  std::vector<Piece> pieces;
  for (size_t c = 0; c < curves.size(); ++c) {
    const size_t begin = net.curve_begin[c], count = net.curve_begin[c + 1] - begin;
    const size_t links = curves[c].closed && count > 2 ? count : count - (count > 0);
    for (size_t i = 0; i < links; ++i) {
      const int a = net.node_of[begin + i], b = net.node_of[begin + (i + 1) % count];
      if (a == b) continue;
      const auto [face, edge] = piece_support(net.nodes[a], net.nodes[b], a, b, F, t);
      if (face < 0 && edge < 0)
        throw std::invalid_argument("cut: " + point_name(c, i) + " and the next lie on no common face");
      pieces.push_back({std::min(a, b), std::max(a, b), face, edge, curves[c].label_a, curves[c].label_b});
    }
  }
  std::sort(pieces.begin(), pieces.end(), [](const Piece& x, const Piece& y) { return x.key() < y.key(); });
  pieces.erase(
      std::unique(pieces.begin(), pieces.end(), [](const Piece& x, const Piece& y) { return x.key() == y.key(); }),
      pieces.end());
  return pieces;
}

std::vector<int> prune_loose_pieces(const MeshTopology& t, const std::vector<Node>& nodes, std::vector<Piece>& pieces) {
  auto on_mesh_boundary = [&](int node) {
    const Node& x = nodes[node];
    if (x.kind == VertexOrigin::Vertex) return t.is_boundary_vertex[x.index] != 0;
    return x.kind == VertexOrigin::Edge && t.edge_faces(x.index, 1) < 0;
  };
  std::vector<int> degree(nodes.size(), 0);
  for (const auto& p : pieces) ++degree[p.u], ++degree[p.w];
  for (bool pruned = true; pruned;) {
    pruned = false;
    for (auto& p : pieces) {
      if (p.u < 0) continue;
      const bool loose = (degree[p.u] == 1 && !on_mesh_boundary(p.u)) || (degree[p.w] == 1 && !on_mesh_boundary(p.w));
      if (!loose) continue;
      --degree[p.u], --degree[p.w];
      p.u = p.w = -1;
      pruned = true;
    }
  }
  pieces.erase(std::remove_if(pieces.begin(), pieces.end(), [](const Piece& p) { return p.u < 0; }), pieces.end());
  return degree;
}

}  // namespace cut_detail
}  // namespace segrefine
