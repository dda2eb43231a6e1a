// The cut mesh's vertices and faces: the nodes still on a piece numbered after the input vertices, and every face a
// curve reaches re-triangulated in its plane with its points and pieces (cut_triangulate.h).
#include <Eigen/Geometry>
#include <numeric>
#include <stdexcept>
#include <string>
#include <unordered_map>

#include "cut_internal.h"
#include "segrefine/cut_triangulate.h"

namespace segrefine {
namespace cut_detail {
namespace {

// The barycentric coordinates of a face's corners 0, 1, 2.
const std::array<Vec3, 3> kUnit = {Vec3::UnitX(), Vec3::UnitY(), Vec3::UnitZ()};

// The kept edge nodes per edge, face nodes and face pieces per face, as CSR ranges (kept.new_id and kept_nodes set).
void index_kept_nodes(const MeshTopology& t, const CurveNetwork& net, KeptNodes& kept) {
  const int n = t.num_vertices, m = t.num_faces, num_edges = static_cast<int>(t.edges.rows());
  kept.edge_begin.assign(num_edges + 1, 0);
  kept.face_node_begin.assign(m + 1, 0);
  kept.face_piece_begin.assign(m + 1, 0);
  for (int id = n; id < kept.num_vertices; ++id) {
    const Node& x = net.nodes[kept.kept_nodes[id]];
    ++(x.kind == VertexOrigin::Edge ? kept.edge_begin[x.index + 1] : kept.face_node_begin[x.index + 1]);
  }
  const auto& pieces = net.pieces;
  for (size_t p = 0; p < pieces.size(); ++p)
    if (pieces[p].face >= 0) ++kept.face_piece_begin[pieces[p].face + 1];
  std::partial_sum(kept.edge_begin.begin(), kept.edge_begin.end(), kept.edge_begin.begin());
  std::partial_sum(kept.face_node_begin.begin(), kept.face_node_begin.end(), kept.face_node_begin.begin());
  std::partial_sum(kept.face_piece_begin.begin(), kept.face_piece_begin.end(), kept.face_piece_begin.begin());
  kept.first_face_node = n + kept.edge_begin[num_edges];
  kept.face_pieces.resize(kept.face_piece_begin[m]);
  std::vector<int> fill(kept.face_piece_begin.begin(), kept.face_piece_begin.end() - 1);
  for (size_t p = 0; p < pieces.size(); ++p)
    if (pieces[p].face >= 0) kept.face_pieces[fill[pieces[p].face]++] = static_cast<int>(p);
}

// Face f, which a curve reaches, as triangles of its corners, the points on its sides and inside it, with every
// piece inside it an edge; appended to out.
void split_face(int f, const Vertices& V, const Faces& F, const MeshTopology& t, const CurveNetwork& net,
                const KeptNodes& kept, CutFaces& out) {
  const int n = t.num_vertices;
  // The face in its plane: corner 0 at the origin, corner 1 on the x axis, corner 2 above it.
  const Vec3 a = V.row(F(f, 0)), b = V.row(F(f, 1)), c = V.row(F(f, 2));
  const double ab = (b - a).norm();
  const Eigen::Vector2d corner2d[3] = {{0, 0}, {ab, 0}, {(c - a).dot(b - a) / ab, (b - a).cross(c - a).norm() / ab}};
  SubdividedTriangle triangle;
  std::vector<int> ids;  // kept id of each local point
  std::vector<Vec3> local_barycentric;
  std::unordered_map<int, int> local;
  auto add_point = [&](int id, const Vec3& lambda, int sides) {
    local[id] = static_cast<int>(ids.size());
    ids.push_back(id);
    local_barycentric.push_back(lambda);
    triangle.points.push_back(lambda[0] * corner2d[0] + lambda[1] * corner2d[1] + lambda[2] * corner2d[2]);
    triangle.sides.push_back(sides);
    return local[id];
  };
  const auto& edge_begin = kept.edge_begin;
  for (int k = 0; k < 3; ++k) {
    triangle.boundary.push_back(add_point(F(f, k), kUnit[k], (1 << k) | (1 << ((k + 2) % 3))));
    const int e = t.face_edges(f, k);
    const bool forward = t.edges(e, 0) == F(f, k);
    for (int q = 0; q < edge_begin[e + 1] - edge_begin[e]; ++q) {
      const int id = n + (forward ? edge_begin[e] + q : edge_begin[e + 1] - 1 - q);
      const double node_t = net.nodes[kept.kept_nodes[id]].t;
      const double s = forward ? node_t : 1 - node_t;  // from corner k
      triangle.boundary.push_back(add_point(id, (1 - s) * kUnit[k] + s * kUnit[(k + 1) % 3], 1 << k));
    }
  }
  const int face_nodes = kept.first_face_node;
  for (int id = face_nodes + kept.face_node_begin[f]; id < face_nodes + kept.face_node_begin[f + 1]; ++id)
    add_point(id, net.nodes[kept.kept_nodes[id]].barycentric, 0);
  for (int p = kept.face_piece_begin[f]; p < kept.face_piece_begin[f + 1]; ++p) {
    const Piece& piece = net.pieces[kept.face_pieces[p]];
    triangle.constraints.push_back({local.at(kept.new_id[piece.u]), local.at(kept.new_id[piece.w])});
  }
  std::vector<std::array<int, 3>> triangles;
  try {
    triangles = triangulate_subdivided_triangle(triangle);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument("cut: face " + std::to_string(f) + ": " + e.what());
  } catch (const std::runtime_error& e) {
    throw std::runtime_error("cut: face " + std::to_string(f) + ": " + e.what());
  }
  for (const auto& tri : triangles) {
    out.faces.push_back({ids[tri[0]], ids[tri[1]], ids[tri[2]]});
    out.parents.push_back(f);
    out.corner_barycentric.push_back({local_barycentric[tri[0]], local_barycentric[tri[1]], local_barycentric[tri[2]]});
  }
}

}  // namespace

std::vector<int> KeptNodes::edge_chain(const MeshTopology& t, int e) const {
  std::vector<int> chain = {t.edges(e, 0)};
  for (int id = input_vertices + edge_begin[e]; id < input_vertices + edge_begin[e + 1]; ++id) chain.push_back(id);
  chain.push_back(t.edges(e, 1));
  return chain;
}

KeptNodes keep_nodes(const MeshTopology& t, const CurveNetwork& net) {
  const int n = t.num_vertices, num_nodes = static_cast<int>(net.nodes.size());
  KeptNodes kept;
  kept.input_vertices = n;
  kept.new_id.assign(num_nodes, -1);
  int num_new = n;
  for (int v = 0; v < n; ++v) kept.new_id[v] = v;
  for (int k = n; k < num_nodes; ++k)
    if (net.degree[k] > 0) kept.new_id[k] = num_new++;
  kept.num_vertices = num_new;
  for (int k = 0; k < num_nodes; ++k)
    if (kept.new_id[k] >= 0) kept.kept_nodes.push_back(k);
  index_kept_nodes(t, net, kept);
  return kept;
}

void write_vertices(const Vertices& V, const Faces& F, const MeshTopology& t, const std::vector<Node>& nodes,
                    const KeptNodes& kept, CutResult& result) {
  const int num_new = kept.num_vertices;
  result.V.resize(num_new, 3);
  result.origin_kind.resize(num_new);
  result.origin_index.resize(num_new);
  result.origin_vertices.resize(num_new, 3);
  result.origin_weights.resize(num_new, 3);
  for (int id = 0; id < num_new; ++id) {
    const Node& x = nodes[kept.kept_nodes[id]];
    result.origin_kind[id] = x.kind;
    result.origin_index[id] = x.index;
    if (x.kind == VertexOrigin::Vertex) {
      result.origin_vertices.row(id).setConstant(x.index);
      result.origin_weights.row(id) << 1, 0, 0;
    } else if (x.kind == VertexOrigin::Edge) {
      result.origin_vertices.row(id) << t.edges(x.index, 0), t.edges(x.index, 1), t.edges(x.index, 1);
      result.origin_weights.row(id) << 1 - x.t, x.t, 0;
    } else {
      result.origin_vertices.row(id) = F.row(x.index);
      result.origin_weights.row(id) = x.barycentric.transpose();
    }
    Vec3 position = Vec3::Zero();
    for (int k = 0; k < 3; ++k) position += result.origin_weights(id, k) * Vec3(V.row(result.origin_vertices(id, k)));
    result.V.row(id) = position;
  }
}

CutFaces cut_faces(const Vertices& V, const Faces& F, const MeshTopology& t, const CurveNetwork& net,
                   const KeptNodes& kept) {
  CutFaces out;
  for (int f = 0; f < t.num_faces; ++f) {
    bool touched = kept.face_node_begin[f + 1] > kept.face_node_begin[f] ||
                   kept.face_piece_begin[f + 1] > kept.face_piece_begin[f];
    for (int k = 0; k < 3 && !touched; ++k)
      touched = kept.edge_begin[t.face_edges(f, k) + 1] > kept.edge_begin[t.face_edges(f, k)];
    if (touched) {
      split_face(f, V, F, t, net, kept, out);
      continue;
    }
    out.faces.push_back({F(f, 0), F(f, 1), F(f, 2)});
    out.parents.push_back(f);
    out.corner_barycentric.push_back(kUnit);
  }
  return out;
}

void write_faces(const CutFaces& cut, CutResult& result) {
  const int num_faces = static_cast<int>(cut.faces.size());
  result.F.resize(num_faces, 3);
  result.face_parents.resize(num_faces);
  result.corner_barycentric.resize(3 * num_faces, 3);
  for (int f = 0; f < num_faces; ++f) {
    for (int k = 0; k < 3; ++k) {
      result.F(f, k) = cut.faces[f][k];
      result.corner_barycentric.row(3 * f + k) = cut.corner_barycentric[f][k].transpose();
    }
    result.face_parents[f] = cut.parents[f];
  }
}

}  // namespace cut_detail
}  // namespace segrefine
