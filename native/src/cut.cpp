#include "segrefine/cut.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <climits>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>
#include <tuple>
#include <unordered_map>

#include "segrefine/cut_triangulate.h"
#include "segrefine/mesh_topology.h"

namespace segrefine {
namespace {

// Where a curve point ends up after rules 1 and 2 of the snapping rule (cut.h).
struct Place {
  VertexOrigin kind = VertexOrigin::Vertex;
  int index = -1;
  double t = 0;        // Edge
  Vec3 barycentric;    // Face
  bool moved = false;  // rule 1 or 2 applied
};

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

std::string point_name(size_t curve, size_t point) {
  return "curve " + std::to_string(curve) + " point " + std::to_string(point);
}

// Rules 1 and 2 for one curve point; distance the snapping distance.
Place place_point(const CurvePoint& p, const Vertices& V, const Faces& F, const MeshTopology& t, double distance,
                  const std::string& name) {
  Place place;
  if (p.edge >= 0) {
    if (p.edge >= t.edges.rows())
      throw std::invalid_argument("cut: " + name + ": edge " + std::to_string(p.edge) + " out of range");
    if (!(p.edge_t >= 0 && p.edge_t <= 1))
      throw std::invalid_argument("cut: " + name + ": edge_t " + std::to_string(p.edge_t) + " outside [0, 1]");
    place.kind = VertexOrigin::Edge;
    place.index = p.edge;
    place.t = p.edge_t;
  } else {
    if (p.edge != -1 || p.face < 0 || p.face >= F.rows())
      throw std::invalid_argument("cut: " + name + ": a point inside a face needs edge -1 and a face in range");
    const Vec3& b = p.barycentric;
    if (!b.allFinite() || b.minCoeff() < -1e-9 || std::abs(b.sum() - 1) > 1e-9)
      throw std::invalid_argument("cut: " + name + ": barycentric coordinates must be >= 0 and sum to 1");
    const Vec3 lambda = b.cwiseMax(0.0) / b.cwiseMax(0.0).sum();
    // Distance to the side opposite corner k: lambda_k times that corner's height, 2 area / |side|.
    const Vec3 corner[3] = {V.row(F(p.face, 0)), V.row(F(p.face, 1)), V.row(F(p.face, 2))};
    const double twice_area = (corner[1] - corner[0]).cross(corner[2] - corner[0]).norm();
    Vec3 side_distance;
    for (int k = 0; k < 3; ++k)
      side_distance[k] = lambda[k] * twice_area / (corner[(k + 2) % 3] - corner[(k + 1) % 3]).norm();
    const int small = (side_distance.array() < distance).count();
    if (small >= 2) {
      int k;
      lambda.maxCoeff(&k);
      place.index = F(p.face, k);
      place.moved = true;
      return place;
    }
    if (small == 0) {
      place.kind = VertexOrigin::Face;
      place.index = p.face;
      place.barycentric = lambda;
      return place;
    }
    // Onto the side opposite the small coordinate's corner k: from corner i = k + 1 to corner j = k + 2.
    int k;
    side_distance.minCoeff(&k);
    const int i = (k + 1) % 3, j = (k + 2) % 3;
    const int e = t.face_edges(p.face, i);
    const double s = lambda[j] / (lambda[i] + lambda[j]);
    place.kind = VertexOrigin::Edge;
    place.index = e;
    place.t = t.edges(e, 0) == F(p.face, i) ? s : 1 - s;
    place.moved = true;
  }
  const double length = (V.row(t.edges(place.index, 1)) - V.row(t.edges(place.index, 0))).norm();
  if (place.t * length < distance || (1 - place.t) * length < distance) {
    place.index = t.edges(place.index, place.t * length < distance ? 0 : 1);
    place.kind = VertexOrigin::Vertex;
    place.moved = true;
  }
  return place;
}

bool node_on_edge(const Node& node, int e, const MeshTopology& t) {
  if (node.kind == VertexOrigin::Vertex) return t.edges(e, 0) == node.index || t.edges(e, 1) == node.index;
  return node.kind == VertexOrigin::Edge && node.index == e;
}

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

struct UnionFind {
  std::vector<int> parent;
  explicit UnionFind(int n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int find(int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  }
  void unite(int a, int b) { parent[find(a)] = find(b); }
};

}  // namespace

CutResult cut_mesh(const Vertices& V, const Faces& F, const std::vector<Curve>& curves, const IntVector& vertex_labels,
                   const CutOptions& options) {
  const MeshTopology t = build_topology(V, F);
  const int n = t.num_vertices, m = t.num_faces, num_edges = static_cast<int>(t.edges.rows());
  if (vertex_labels.size() != n)
    throw std::invalid_argument("cut: vertex_labels has " + std::to_string(vertex_labels.size()) + " entries for " +
                                std::to_string(n) + " vertices");
  if (!(options.snap_tolerance >= 0 && options.snap_tolerance < 0.01))
    throw std::invalid_argument("cut: snap_tolerance must lie in [0, 0.01)");
  // The snapping distance, on the scale of build_topology's zero-area floor (the bounding box's diagonal).
  const double snap_distance = options.snap_tolerance * (V.colwise().maxCoeff() - V.colwise().minCoeff()).norm();

  // Rules 1 and 2, point by point (raw points numbered curve by curve).
  std::vector<Place> places;
  std::vector<size_t> curve_begin = {0};
  for (size_t c = 0; c < curves.size(); ++c) {
    for (size_t i = 0; i < curves[c].points.size(); ++i)
      places.push_back(place_point(curves[c].points[i], V, F, t, snap_distance, point_name(c, i)));
    curve_begin.push_back(places.size());
  }

  // Rule 3 and the nodes: input vertices keep their ids, then edge clusters by edge and t, then face clusters.
  std::vector<Node> nodes(n);
  for (int v = 0; v < n; ++v) nodes[v].index = v;
  std::vector<int> node_of(places.size(), -1);
  int snapped = 0;
  std::vector<int> order;
  for (size_t p = 0; p < places.size(); ++p) {
    if (places[p].kind == VertexOrigin::Vertex) node_of[p] = places[p].index;
    if (places[p].moved) ++snapped;
    if (places[p].kind == VertexOrigin::Edge) order.push_back(static_cast<int>(p));
  }
  std::sort(order.begin(), order.end(), [&](int x, int y) {
    return std::make_pair(places[x].index, places[x].t) < std::make_pair(places[y].index, places[y].t);
  });
  // Makes the members of a cluster one node at their mean (t or barycentric coordinates).
  auto close_cluster = [&](const std::vector<int>& members, VertexOrigin kind) {
    Node node;
    node.kind = kind;
    node.index = places[members[0]].index;
    for (int p : members) node.t += places[p].t, node.barycentric += places[p].barycentric;
    node.t /= members.size();
    node.barycentric /= static_cast<double>(members.size());
    const int id = static_cast<int>(nodes.size());
    for (int p : members) {
      node_of[p] = id;
      const bool same = kind == VertexOrigin::Edge ? places[p].t == node.t : places[p].barycentric == node.barycentric;
      if (!same && !places[p].moved) ++snapped;
    }
    nodes.push_back(node);
  };
  for (size_t k = 0; k < order.size();) {
    std::vector<int> members = {order[k]};
    const int e = places[members[0]].index;
    const double length = (V.row(t.edges(e, 1)) - V.row(t.edges(e, 0))).norm();
    for (++k; k < order.size() && places[order[k]].index == e &&
              (places[order[k]].t - places[order[k - 1]].t) * length < snap_distance;
         ++k)
      members.push_back(order[k]);
    close_cluster(members, VertexOrigin::Edge);
  }
  order.clear();
  for (size_t p = 0; p < places.size(); ++p)
    if (places[p].kind == VertexOrigin::Face) order.push_back(static_cast<int>(p));
  std::stable_sort(order.begin(), order.end(), [&](int x, int y) { return places[x].index < places[y].index; });
  for (size_t k = 0; k < order.size();) {
    size_t end = k;
    while (end < order.size() && places[order[end]].index == places[order[k]].index) ++end;
    std::vector<std::vector<int>> clusters;
    const int f = places[order[k]].index;
    const Eigen::Matrix3d corners = (Eigen::Matrix3d() << V.row(F(f, 0)), V.row(F(f, 1)), V.row(F(f, 2))).finished();
    auto position = [&](int p) -> Vec3 { return corners.transpose() * places[p].barycentric; };
    for (size_t q = k; q < end; ++q) {
      const Vec3 x = position(order[q]);
      auto near = [&](const std::vector<int>& c) { return (position(c[0]) - x).norm() < snap_distance; };
      const auto it = std::find_if(clusters.begin(), clusters.end(), near);
      if (it == clusters.end())
        clusters.push_back({order[q]});
      else
        it->push_back(order[q]);
    }
    for (const auto& c : clusters) close_cluster(c, VertexOrigin::Face);
    k = end;
  }
  const int num_nodes = static_cast<int>(nodes.size());

  // Pieces between consecutive points, without repeats or pieces that snapping collapsed.
  std::vector<Piece> pieces;
  for (size_t c = 0; c < curves.size(); ++c) {
    const size_t begin = curve_begin[c], count = curve_begin[c + 1] - begin;
    const size_t links = curves[c].closed && count > 2 ? count : count - (count > 0);
    for (size_t i = 0; i < links; ++i) {
      const int a = node_of[begin + i], b = node_of[begin + (i + 1) % count];
      if (a == b) continue;
      const auto [face, edge] = piece_support(nodes[a], nodes[b], a, b, F, t);
      if (face < 0 && edge < 0)
        throw std::invalid_argument("cut: " + point_name(c, i) + " and the next lie on no common face");
      pieces.push_back({std::min(a, b), std::max(a, b), face, edge, curves[c].label_a, curves[c].label_b});
    }
  }
  std::sort(pieces.begin(), pieces.end(), [](const Piece& x, const Piece& y) { return x.key() < y.key(); });
  pieces.erase(
      std::unique(pieces.begin(), pieces.end(), [](const Piece& x, const Piece& y) { return x.key() == y.key(); }),
      pieces.end());

  // Drop pieces that end inside the mesh at a node no other piece reaches (slits left by collapsed slivers).
  auto on_mesh_boundary = [&](int node) {
    const Node& x = nodes[node];
    if (x.kind == VertexOrigin::Vertex) return t.is_boundary_vertex[x.index] != 0;
    return x.kind == VertexOrigin::Edge && t.edge_faces(x.index, 1) < 0;
  };
  std::vector<int> degree(num_nodes, 0);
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

  // New ids: input vertices, then the nodes still on a piece.
  std::vector<int> new_id(num_nodes, -1);
  int num_new = n;
  for (int v = 0; v < n; ++v) new_id[v] = v;
  for (int k = n; k < num_nodes; ++k)
    if (degree[k] > 0) new_id[k] = num_new++;
  CutResult result;
  result.snapped_points = snapped;
  result.V.resize(num_new, 3);
  result.origin_kind.resize(num_new);
  result.origin_index.resize(num_new);
  result.origin_vertices.resize(num_new, 3);
  result.origin_weights.resize(num_new, 3);
  std::vector<int> kept_nodes;  // the node behind each new id
  for (int k = 0; k < num_nodes; ++k)
    if (new_id[k] >= 0) kept_nodes.push_back(k);
  for (int id = 0; id < num_new; ++id) {
    const Node& x = nodes[kept_nodes[id]];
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

  // Kept edge nodes per edge (in t order) and face nodes and pieces per face, as CSR ranges of kept ids / pieces.
  std::vector<int> edge_begin(num_edges + 1, 0), face_node_begin(m + 1, 0), face_piece_begin(m + 1, 0);
  for (int id = n; id < num_new; ++id) {
    const Node& x = nodes[kept_nodes[id]];
    ++(x.kind == VertexOrigin::Edge ? edge_begin[x.index + 1] : face_node_begin[x.index + 1]);
  }
  std::vector<int> face_pieces;
  for (size_t p = 0; p < pieces.size(); ++p)
    if (pieces[p].face >= 0) ++face_piece_begin[pieces[p].face + 1];
  std::partial_sum(edge_begin.begin(), edge_begin.end(), edge_begin.begin());
  std::partial_sum(face_node_begin.begin(), face_node_begin.end(), face_node_begin.begin());
  std::partial_sum(face_piece_begin.begin(), face_piece_begin.end(), face_piece_begin.begin());
  const int first_face_node = n + edge_begin[num_edges];  // kept ids: edge nodes by edge, then face nodes by face
  face_pieces.resize(face_piece_begin[m]);
  {
    std::vector<int> fill(face_piece_begin.begin(), face_piece_begin.end() - 1);
    for (size_t p = 0; p < pieces.size(); ++p)
      if (pieces[p].face >= 0) face_pieces[fill[pieces[p].face]++] = static_cast<int>(p);
  }
  // The kept ids along edge e from edges(e, 0) to edges(e, 1).
  auto edge_chain = [&](int e) {
    std::vector<int> chain = {t.edges(e, 0)};
    for (int id = n + edge_begin[e]; id < n + edge_begin[e + 1]; ++id) chain.push_back(id);
    chain.push_back(t.edges(e, 1));
    return chain;
  };

  // Faces: untouched ones copied, the others re-triangulated with their curve pieces.
  std::vector<std::array<int, 3>> faces;
  std::vector<int> parents;
  std::vector<std::array<Vec3, 3>> corner_barycentric;
  const std::array<Vec3, 3> unit = {Vec3::UnitX(), Vec3::UnitY(), Vec3::UnitZ()};
  for (int f = 0; f < m; ++f) {
    bool touched = face_node_begin[f + 1] > face_node_begin[f] || face_piece_begin[f + 1] > face_piece_begin[f];
    for (int k = 0; k < 3 && !touched; ++k)
      touched = edge_begin[t.face_edges(f, k) + 1] > edge_begin[t.face_edges(f, k)];
    if (!touched) {
      faces.push_back({F(f, 0), F(f, 1), F(f, 2)});
      parents.push_back(f);
      corner_barycentric.push_back(unit);
      continue;
    }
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
    for (int k = 0; k < 3; ++k) {
      triangle.boundary.push_back(add_point(F(f, k), unit[k], (1 << k) | (1 << ((k + 2) % 3))));
      const int e = t.face_edges(f, k);
      const bool forward = t.edges(e, 0) == F(f, k);
      for (int q = 0; q < edge_begin[e + 1] - edge_begin[e]; ++q) {
        const int id = n + (forward ? edge_begin[e] + q : edge_begin[e + 1] - 1 - q);
        const double s = forward ? nodes[kept_nodes[id]].t : 1 - nodes[kept_nodes[id]].t;  // from corner k
        triangle.boundary.push_back(add_point(id, (1 - s) * unit[k] + s * unit[(k + 1) % 3], 1 << k));
      }
    }
    for (int id = first_face_node + face_node_begin[f]; id < first_face_node + face_node_begin[f + 1]; ++id)
      add_point(id, nodes[kept_nodes[id]].barycentric, 0);
    for (int p = face_piece_begin[f]; p < face_piece_begin[f + 1]; ++p)
      triangle.constraints.push_back(
          {local.at(new_id[pieces[face_pieces[p]].u]), local.at(new_id[pieces[face_pieces[p]].w])});
    std::vector<std::array<int, 3>> triangles;
    try {
      triangles = triangulate_subdivided_triangle(triangle);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("cut: face " + std::to_string(f) + ": " + e.what());
    } catch (const std::runtime_error& e) {
      throw std::runtime_error("cut: face " + std::to_string(f) + ": " + e.what());
    }
    for (const auto& tri : triangles) {
      faces.push_back({ids[tri[0]], ids[tri[1]], ids[tri[2]]});
      parents.push_back(f);
      corner_barycentric.push_back({local_barycentric[tri[0]], local_barycentric[tri[1]], local_barycentric[tri[2]]});
    }
  }
  const int num_faces = static_cast<int>(faces.size());
  result.F.resize(num_faces, 3);
  result.face_parents.resize(num_faces);
  result.corner_barycentric.resize(3 * num_faces, 3);
  for (int f = 0; f < num_faces; ++f) {
    for (int k = 0; k < 3; ++k) {
      result.F(f, k) = faces[f][k];
      result.corner_barycentric.row(3 * f + k) = corner_barycentric[f][k].transpose();
    }
    result.face_parents[f] = parents[f];
  }

  // Curve edges of the cut mesh, with the labels on either side.
  struct CurveEdge {
    std::pair<int, int> key;
    int label_a, label_b;
  };
  std::vector<CurveEdge> curve_edges;
  for (const auto& p : pieces) {
    const int u = new_id[p.u], w = new_id[p.w];
    if (p.face >= 0) {
      curve_edges.push_back({{std::min(u, w), std::max(u, w)}, p.label_a, p.label_b});
      continue;
    }
    const auto chain = edge_chain(p.edge);
    auto iu = std::find(chain.begin(), chain.end(), u) - chain.begin();
    auto iw = std::find(chain.begin(), chain.end(), w) - chain.begin();
    if (iu > iw) std::swap(iu, iw);
    for (auto k = iu; k < iw; ++k)
      curve_edges.push_back(
          {{std::min(chain[k], chain[k + 1]), std::max(chain[k], chain[k + 1])}, p.label_a, p.label_b});
  }
  std::sort(curve_edges.begin(), curve_edges.end(),
            [](const CurveEdge& x, const CurveEdge& y) { return x.key < y.key; });
  curve_edges.erase(std::unique(curve_edges.begin(), curve_edges.end(),
                                [](const CurveEdge& x, const CurveEdge& y) { return x.key == y.key; }),
                    curve_edges.end());
  auto curve_edge = [&](const std::pair<int, int>& key) -> const CurveEdge* {
    const auto it = std::lower_bound(curve_edges.begin(), curve_edges.end(), key,
                                     [](const CurveEdge& x, const std::pair<int, int>& k) { return x.key < k; });
    return it != curve_edges.end() && it->key == key ? &*it : nullptr;
  };

  // Regions: faces joined across every edge that is not a curve edge.
  std::vector<std::pair<std::pair<int, int>, int>> face_edges;
  face_edges.reserve(3 * num_faces);
  for (int f = 0; f < num_faces; ++f)
    for (int k = 0; k < 3; ++k) {
      const int u = faces[f][k], w = faces[f][(k + 1) % 3];
      face_edges.push_back({{std::min(u, w), std::max(u, w)}, f});
    }
  std::sort(face_edges.begin(), face_edges.end());
  UnionFind regions(num_faces);
  std::vector<std::tuple<int, int, const CurveEdge*>> across;  // faces on either side of a curve edge
  for (size_t k = 0; k + 1 < face_edges.size(); ++k) {
    if (face_edges[k].first != face_edges[k + 1].first) continue;
    const CurveEdge* ce = curve_edge(face_edges[k].first);
    if (ce)
      across.emplace_back(face_edges[k].second, face_edges[k + 1].second, ce);
    else
      regions.unite(face_edges[k].second, face_edges[k + 1].second);
  }

  // A region's label is that of its input vertices off the curves; regions without one take it across a curve.
  // A vertex a curve point was snapped to does not vote even if its pieces collapsed: the segment it carried was
  // thinner than the tolerance and vanished.
  std::vector<char> on_curve(n, 0);
  for (int v = 0; v < n; ++v) on_curve[v] = degree[v] > 0;
  for (size_t p = 0; p < places.size(); ++p)
    if (node_of[p] < n) on_curve[node_of[p]] = 1;
  std::vector<int> region_label(num_faces, INT_MIN), region_witness(num_faces, -1);
  for (int f = 0; f < num_faces; ++f)
    for (int v : faces[f]) {
      if (v >= n || on_curve[v]) continue;
      const int r = regions.find(f);
      if (region_label[r] == INT_MIN) {
        region_label[r] = vertex_labels[v], region_witness[r] = v;
      } else if (region_label[r] != vertex_labels[v]) {
        throw std::invalid_argument("cut: the curves do not separate the labels: vertices " +
                                    std::to_string(region_witness[r]) + " (label " + std::to_string(region_label[r]) +
                                    ") and " + std::to_string(v) + " (label " + std::to_string(vertex_labels[v]) +
                                    ") lie in one region");
      }
    }
  for (bool changed = true; changed;) {
    changed = false;
    for (const auto& [f0, f1, ce] : across) {
      const int r0 = regions.find(f0), r1 = regions.find(f1);
      for (const auto& [known, unknown] : {std::make_pair(r0, r1), std::make_pair(r1, r0)}) {
        if (region_label[known] == INT_MIN || region_label[unknown] != INT_MIN) continue;
        if (region_label[known] == ce->label_a)
          region_label[unknown] = ce->label_b, changed = true;
        else if (region_label[known] == ce->label_b)
          region_label[unknown] = ce->label_a, changed = true;
      }
    }
  }
  result.face_labels.resize(num_faces);
  for (int f = 0; f < num_faces; ++f) {
    const int label = region_label[regions.find(f)];
    if (label == INT_MIN)
      throw std::invalid_argument("cut: the region of face " + std::to_string(f) + " (in input face " +
                                  std::to_string(parents[f]) +
                                  ") holds no input vertex and its label cannot be inferred");
    result.face_labels[f] = label;
  }
  // The curve edges that separate two labels (a piece left between faces of one label, where snapping merged a
  // sliver's two sides, cuts nothing).
  std::vector<char> separates(curve_edges.size(), 0);
  for (const auto& [f0, f1, ce] : across)
    separates[ce - curve_edges.data()] = result.face_labels[f0] != result.face_labels[f1];
  std::vector<std::pair<int, int>> kept_edges;
  for (size_t k = 0; k < curve_edges.size(); ++k)
    if (separates[k]) kept_edges.push_back(curve_edges[k].key);
  result.curve_edges.resize(static_cast<Eigen::Index>(kept_edges.size()), 2);
  for (size_t k = 0; k < kept_edges.size(); ++k) result.curve_edges.row(k) << kept_edges[k].first, kept_edges[k].second;
  result.input_vertices = n;
  result.input_faces = m;
  return result;
}

Eigen::MatrixXd interpolate_vertex_values(const CutResult& cut, const Eigen::MatrixXd& values) {
  if (values.rows() != cut.input_vertices)
    throw std::invalid_argument("interpolate_vertex_values: " + std::to_string(values.rows()) + " rows for " +
                                std::to_string(cut.input_vertices) + " input vertices");
  Eigen::MatrixXd out(cut.V.rows(), values.cols());
  for (Eigen::Index v = 0; v < cut.V.rows(); ++v) {
    out.row(v) = cut.origin_weights(v, 0) * values.row(cut.origin_vertices(v, 0));
    for (int k = 1; k < 3; ++k) out.row(v) += cut.origin_weights(v, k) * values.row(cut.origin_vertices(v, k));
  }
  return out;
}

Eigen::MatrixXd interpolate_corner_values(const CutResult& cut, const Eigen::MatrixXd& corner_values) {
  if (corner_values.rows() != 3 * static_cast<Eigen::Index>(cut.input_faces))
    throw std::invalid_argument("interpolate_corner_values: " + std::to_string(corner_values.rows()) +
                                " rows for 3 x " + std::to_string(cut.input_faces) + " input faces");
  Eigen::MatrixXd out(3 * cut.F.rows(), corner_values.cols());
  for (Eigen::Index row = 0; row < out.rows(); ++row) {
    const Eigen::Index parent = cut.face_parents[row / 3];
    out.row(row) = cut.corner_barycentric(row, 0) * corner_values.row(3 * parent);
    for (int k = 1; k < 3; ++k) out.row(row) += cut.corner_barycentric(row, k) * corner_values.row(3 * parent + k);
  }
  return out;
}

MeshPart extract_part(const Vertices& V, const Faces& F, const IntVector& face_labels, int label) {
  if (face_labels.size() != F.rows())
    throw std::invalid_argument("extract_part: face_labels has " + std::to_string(face_labels.size()) +
                                " entries for " + std::to_string(F.rows()) + " faces");
  std::vector<int> faces;
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    if (face_labels[f] == label) faces.push_back(static_cast<int>(f));
  const int m = static_cast<int>(faces.size());
  // Corners 3 i + k of the part's faces; corners at one vertex join across every edge two part faces share, so a
  // vertex's corners fall into one class per fan of the part around it.
  auto corner_at = [&](int i, int v) {
    for (int k = 0; k < 3; ++k)
      if (F(faces[i], k) == v) return 3 * i + k;
    return -1;
  };
  std::vector<std::tuple<int, int, int>> edges;  // (smaller vertex, larger vertex, face i)
  edges.reserve(3 * m);
  for (int i = 0; i < m; ++i)
    for (int k = 0; k < 3; ++k) {
      const int u = F(faces[i], k), w = F(faces[i], (k + 1) % 3);
      edges.emplace_back(std::min(u, w), std::max(u, w), i);
    }
  std::sort(edges.begin(), edges.end());
  UnionFind fans(3 * m);
  for (size_t k = 0; k + 1 < edges.size(); ++k) {
    const auto [u, w, i] = edges[k];
    const auto [u2, w2, j] = edges[k + 1];
    if (u != u2 || w != w2) continue;
    fans.unite(corner_at(i, u), corner_at(j, u));
    fans.unite(corner_at(i, w), corner_at(j, w));
  }
  MeshPart part;
  std::vector<int> class_vertex(3 * m, -1), vertices;
  part.F.resize(m, 3);
  for (int i = 0; i < m; ++i)
    for (int k = 0; k < 3; ++k) {
      int& id = class_vertex[fans.find(3 * i + k)];
      if (id < 0) id = static_cast<int>(vertices.size()), vertices.push_back(F(faces[i], k));
      part.F(i, k) = id;
    }
  part.vertices = Eigen::Map<const IntVector>(vertices.data(), static_cast<Eigen::Index>(vertices.size()));
  part.faces = Eigen::Map<const IntVector>(faces.data(), m);
  part.V.resize(static_cast<Eigen::Index>(vertices.size()), 3);
  for (size_t v = 0; v < vertices.size(); ++v) part.V.row(v) = V.row(vertices[v]);
  return part;
}

}  // namespace segrefine
