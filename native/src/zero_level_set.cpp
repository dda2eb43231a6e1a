#include "segrefine/zero_level_set.h"

#include <Eigen/LU>
#include <algorithm>
#include <array>
#include <climits>
#include <stdexcept>

namespace segrefine {
namespace {

// A vertex of the curve network: a crossed edge or a junction, with the segments (face pieces) meeting there.
struct Node {
  CurvePoint point;
  int label_a = -1, label_b = -1;  // the two phases of an edge node (unused for a junction)
  std::array<int, 3> segments{-1, -1, -1};
  int degree = 0;
  bool junction = false;
};

struct Segment {
  int node0, node1;
  bool visited = false;
  int other(int node) const { return node == node0 ? node1 : node0; }
};

CurvePoint point_in_face(const Vertices& V, const Faces& F, int face, const Vec3& barycentric) {
  CurvePoint p;
  p.face = face;
  p.barycentric = barycentric;
  p.xyz = barycentric[0] * Vec3(V.row(F(face, 0))) + barycentric[1] * Vec3(V.row(F(face, 1))) +
          barycentric[2] * Vec3(V.row(F(face, 2)));
  return p;
}

// Where phi_a = phi_b = phi_c inside the face (corners carry a, b, c), clamped into the face.
Vec3 junction_barycentric(const Faces& F, int face, int a, int b, int c, const std::function<double(int, int)>& phi) {
  Eigen::Matrix3d M;
  for (int k = 0; k < 3; ++k) {
    const int v = F(face, k);
    const double pa = phi(v, a), pb = phi(v, b), pc = phi(v, c);
    M(0, k) = pa - pb;
    M(1, k) = pb - pc;
    M(2, k) = 1;
  }
  const Eigen::FullPivLU<Eigen::Matrix3d> lu(M);
  Vec3 lambda = Vec3::Constant(1.0 / 3);
  if (lu.isInvertible()) {
    const Vec3 solved = lu.solve(Vec3(0, 0, 1));
    if (solved.allFinite()) lambda = solved.cwiseMax(0.0);
  }
  const double sum = lambda.sum();
  return sum > 0 ? Vec3(lambda / sum) : Vec3::Constant(1.0 / 3);
}

}  // namespace

ZeroLevelSet extract_zero_level_set(const Vertices& V, const Faces& F, const MeshTopology& t,
                                    const IntVector& vertex_labels, const std::function<double(int, int)>& phi,
                                    const std::vector<int>* vertices) {
  if (vertex_labels.size() != t.num_vertices)
    throw std::invalid_argument("extract_zero_level_set: vertex_labels must have one entry per vertex");
  auto check = [&](int v) {
    if (vertex_labels[v] < -1)
      throw std::invalid_argument("extract_zero_level_set: vertex " + std::to_string(v) + " has label " +
                                  std::to_string(vertex_labels[v]) + " (labels are >= 0, or -1 for unlabelled)");
  };

  // Crossed edges (ends of different labels), sorted: from the given vertices' faces, or from every edge.
  std::vector<int> crossed_edges;
  if (vertices) {
    for (int v : *vertices) {
      check(v);
      for (int w : t.vertex_neighbors[v])
        if (w > v && vertex_labels[w] != vertex_labels[v]) crossed_edges.push_back(t.edge_between(v, w));
    }
    std::sort(crossed_edges.begin(), crossed_edges.end());
  } else {
    for (int v = 0; v < t.num_vertices; ++v) check(v);
    for (int e = 0; e < static_cast<int>(t.edges.rows()); ++e)
      if (vertex_labels[t.edges(e, 0)] != vertex_labels[t.edges(e, 1)]) crossed_edges.push_back(e);
  }
  // Node n is crossed_edges[n]; -1 for an edge that is not crossed.
  auto edge_node = [&](int e) {
    const auto it = std::lower_bound(crossed_edges.begin(), crossed_edges.end(), e);
    return it != crossed_edges.end() && *it == e ? static_cast<int>(it - crossed_edges.begin()) : -1;
  };

  // Edge nodes, in edge order.
  std::vector<Node> nodes;
  nodes.reserve(crossed_edges.size());
  for (int e : crossed_edges) {
    const int u = t.edges(e, 0), w = t.edges(e, 1);
    const int a = vertex_labels[u], b = vertex_labels[w];
    // d = phi_a - phi_b is <= 0 at u (phase a) and >= 0 at w (phase b).
    const double du = phi(u, a) - phi(u, b), dw = phi(w, a) - phi(w, b);
    const double s = du == dw ? 0.5 : std::clamp(du / (du - dw), 0.0, 1.0);
    Node node;
    node.label_a = std::min(a, b);
    node.label_b = std::max(a, b);
    const int face = t.edge_faces(e, 0);
    Vec3 barycentric = Vec3::Zero();
    for (int k = 0; k < 3; ++k) {
      if (F(face, k) == u) barycentric[k] = 1 - s;
      if (F(face, k) == w) barycentric[k] = s;
    }
    node.point = point_in_face(V, F, face, barycentric);
    node.point.edge = e;
    node.point.edge_t = s;
    node.point.xyz = (1 - s) * Vec3(V.row(u)) + s * Vec3(V.row(w));  // exactly on the edge
    nodes.push_back(node);
  }
  const int num_edge_nodes = static_cast<int>(nodes.size());

  // Face pieces: a segment between the two crossed edges of a two-phase face, or three segments to a junction.
  // Each face is visited once, from its lowest crossed edge; faces are then in no particular order, so junctions are
  // sorted by face afterwards.
  std::vector<Segment> segments;
  auto connect = [&](int n0, int n1) {
    const int id = static_cast<int>(segments.size());
    segments.push_back({n0, n1});
    for (int n : {n0, n1}) nodes[n].segments[nodes[n].degree++] = id;
  };
  std::vector<int> junction_faces;
  for (int n = 0; n < num_edge_nodes; ++n) {
    const int e = nodes[n].point.edge;
    for (int side = 0; side < 2; ++side) {
      const int f = t.edge_faces(e, side);
      if (f < 0) continue;
      std::array<int, 3> crossed;
      int count = 0;
      for (int k = 0; k < 3; ++k)
        if (const int node = edge_node(t.face_edges(f, k)); node >= 0) crossed[count++] = node;
      if (*std::min_element(crossed.begin(), crossed.begin() + count) != n) continue;
      if (count == 2) {
        connect(crossed[0], crossed[1]);
      } else {
        junction_faces.push_back(f);
      }
    }
  }
  std::sort(junction_faces.begin(), junction_faces.end());
  ZeroLevelSet result;
  for (int f : junction_faces) {
    Node node;
    node.junction = true;
    node.point = point_in_face(
        V, F, f,
        junction_barycentric(F, f, vertex_labels[F(f, 0)], vertex_labels[F(f, 1)], vertex_labels[F(f, 2)], phi));
    result.junctions.push_back(node.point);
    const int id = static_cast<int>(nodes.size());
    nodes.push_back(node);
    for (int k = 0; k < 3; ++k) connect(edge_node(t.face_edges(f, k)), id);
  }

  // Walk the network: open curves from every end (mesh-boundary points and junctions), then the closed loops.
  auto walk = [&](int start, int segment, bool closed) {
    Curve curve;
    curve.closed = closed;
    // A segment's first node is always an edge node, which knows the two phases.
    curve.label_a = nodes[segments[segment].node0].label_a;
    curve.label_b = nodes[segments[segment].node0].label_b;
    int node = start;
    curve.points.push_back(nodes[node].point);
    while (true) {
      segments[segment].visited = true;
      node = segments[segment].other(node);
      if (closed && node == start) break;
      curve.points.push_back(nodes[node].point);
      if (nodes[node].junction || nodes[node].degree != 2) break;
      segment = nodes[node].segments[0] == segment ? nodes[node].segments[1] : nodes[node].segments[0];
    }
    // Coincident points (a crossing at a vertex shared by two edges) would make degenerate pieces.
    std::vector<CurvePoint> kept;
    for (const auto& p : curve.points)
      if (kept.empty() || p.xyz != kept.back().xyz) kept.push_back(p);
    if (closed && kept.size() > 1 && kept.back().xyz == kept.front().xyz) kept.pop_back();
    curve.points = std::move(kept);
    if (curve.points.size() >= (closed ? 3u : 2u)) result.curves.push_back(std::move(curve));
  };
  for (int n = 0; n < static_cast<int>(nodes.size()); ++n) {
    if (!nodes[n].junction && nodes[n].degree == 2) continue;
    for (int k = 0; k < nodes[n].degree; ++k)
      if (!segments[nodes[n].segments[k]].visited) walk(n, nodes[n].segments[k], false);
  }
  for (int n = 0; n < num_edge_nodes; ++n)
    if (nodes[n].degree == 2 && !segments[nodes[n].segments[0]].visited) walk(n, nodes[n].segments[0], true);

  auto smallest_edge = [](const Curve& c) {
    int e = INT_MAX;
    for (const auto& p : c.points)
      if (p.edge >= 0) e = std::min(e, p.edge);
    return e;
  };
  std::stable_sort(result.curves.begin(), result.curves.end(),
                   [&](const Curve& x, const Curve& y) { return smallest_edge(x) < smallest_edge(y); });
  return result;
}

double curve_length(const Curve& curve) {
  double length = 0;
  for (size_t i = 1; i < curve.points.size(); ++i) length += (curve.points[i].xyz - curve.points[i - 1].xyz).norm();
  if (curve.closed && curve.points.size() > 2) length += (curve.points.front().xyz - curve.points.back().xyz).norm();
  return length;
}

}  // namespace segrefine
