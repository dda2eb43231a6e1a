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

// The curve network: one edge node per crossed edge (in edge order), then the junction nodes, and the segments.
struct Network {
  std::vector<int> crossed_edges;  // sorted: edge node n is on crossed_edges[n]
  std::vector<Node> nodes;
  std::vector<Segment> segments;
  int num_edge_nodes = 0;

  // The node of edge e, -1 for an edge that is not crossed.
  int edge_node(int e) const {
    const auto it = std::lower_bound(crossed_edges.begin(), crossed_edges.end(), e);
    return it != crossed_edges.end() && *it == e ? static_cast<int>(it - crossed_edges.begin()) : -1;
  }
  // A new segment between two nodes.
  void connect(int n0, int n1) {
    const int id = static_cast<int>(segments.size());
    segments.push_back({n0, n1});
    for (int n : {n0, n1}) nodes[n].segments[nodes[n].degree++] = id;
  }
};

// Refuses a vertex label below -1.
void require_label(const IntVector& vertex_labels, int v) {
  if (vertex_labels[v] < -1)
    throw std::invalid_argument("extract_zero_level_set: vertex " + std::to_string(v) + " has label " +
                                std::to_string(vertex_labels[v]) + " (labels are >= 0, or -1 for unlabelled)");
}

// Crossed edges (ends of different labels), sorted: from the given vertices' faces, or from every edge.
std::vector<int> find_crossed_edges(const MeshTopology& t, const IntVector& vertex_labels,
                                    const std::vector<int>* vertices) {
  std::vector<int> crossed_edges;
  if (vertices) {
    for (int v : *vertices) {
      require_label(vertex_labels, v);
      for (int w : t.vertex_neighbors[v])
        if (w > v && vertex_labels[w] != vertex_labels[v]) crossed_edges.push_back(t.edge_between(v, w));
    }
    std::sort(crossed_edges.begin(), crossed_edges.end());
  } else {
    for (int v = 0; v < t.num_vertices; ++v) require_label(vertex_labels, v);
    for (int e = 0; e < static_cast<int>(t.edges.rows()); ++e)
      if (vertex_labels[t.edges(e, 0)] != vertex_labels[t.edges(e, 1)]) crossed_edges.push_back(e);
  }
  return crossed_edges;
}

// The node of crossed edge e: where phi_a = phi_b along it, exactly on the edge.
Node edge_node_at(const Vertices& V, const Faces& F, const MeshTopology& t, const IntVector& vertex_labels,
                  const std::function<double(int, int)>& phi, int e) {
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
  return node;
}

// Face pieces: a segment between the two crossed edges of each two-phase face. Each face is visited once, from its
// lowest crossed edge; faces are then in no particular order. Returns the three-phase faces, sorted.
std::vector<int> connect_two_phase_faces(const MeshTopology& t, Network& net) {
  std::vector<int> junction_faces;
  for (int n = 0; n < net.num_edge_nodes; ++n) {
    const int e = net.nodes[n].point.edge;
    for (int side = 0; side < 2; ++side) {
      const int f = t.edge_faces(e, side);
      if (f < 0) continue;
      std::array<int, 3> crossed;
      int count = 0;
      for (int k = 0; k < 3; ++k)
        if (const int node = net.edge_node(t.face_edges(f, k)); node >= 0) crossed[count++] = node;
      if (*std::min_element(crossed.begin(), crossed.begin() + count) != n) continue;
      if (count == 2) {
        net.connect(crossed[0], crossed[1]);
      } else {
        junction_faces.push_back(f);
      }
    }
  }
  std::sort(junction_faces.begin(), junction_faces.end());
  return junction_faces;
}

// A junction node in each three-phase face, with three segments to its edge nodes; its point also to junctions.
void add_junctions(const Vertices& V, const Faces& F, const MeshTopology& t, const IntVector& vertex_labels,
                   const std::function<double(int, int)>& phi, const std::vector<int>& junction_faces, Network& net,
                   std::vector<CurvePoint>& junctions) {
  for (int f : junction_faces) {
    Node node;
    node.junction = true;
    node.point = point_in_face(
        V, F, f,
        junction_barycentric(F, f, vertex_labels[F(f, 0)], vertex_labels[F(f, 1)], vertex_labels[F(f, 2)], phi));
    junctions.push_back(node.point);
    const int id = static_cast<int>(net.nodes.size());
    net.nodes.push_back(node);
    for (int k = 0; k < 3; ++k) net.connect(net.edge_node(t.face_edges(f, k)), id);
  }
}

// Drops coincident points (a crossing at a vertex shared by two edges), which would make degenerate pieces.
void drop_coincident_points(Curve& curve) {
  std::vector<CurvePoint> kept;
  for (const auto& p : curve.points)
    if (kept.empty() || p.xyz != kept.back().xyz) kept.push_back(p);
  if (curve.closed && kept.size() > 1 && kept.back().xyz == kept.front().xyz) kept.pop_back();
  curve.points = std::move(kept);
}

// The curve from node start along segment, up to an end, a junction or (closed) back to start; kept in curves
// when it has enough points.
void walk_curve(Network& net, int start, int segment, bool closed, std::vector<Curve>& curves) {
  Curve curve;
  curve.closed = closed;
  // A segment's first node is always an edge node, which knows the two phases.
  curve.label_a = net.nodes[net.segments[segment].node0].label_a;
  curve.label_b = net.nodes[net.segments[segment].node0].label_b;
  int node = start;
  curve.points.push_back(net.nodes[node].point);
  while (true) {
    net.segments[segment].visited = true;
    node = net.segments[segment].other(node);
    if (closed && node == start) break;
    curve.points.push_back(net.nodes[node].point);
    if (net.nodes[node].junction || net.nodes[node].degree != 2) break;
    segment = net.nodes[node].segments[0] == segment ? net.nodes[node].segments[1] : net.nodes[node].segments[0];
  }
  drop_coincident_points(curve);
  if (curve.points.size() >= (closed ? 3u : 2u)) curves.push_back(std::move(curve));
}

// Walks the network: open curves from every end (mesh-boundary points and junctions), then the closed loops.
void walk_network(Network& net, std::vector<Curve>& curves) {
  for (int n = 0; n < static_cast<int>(net.nodes.size()); ++n) {
    if (!net.nodes[n].junction && net.nodes[n].degree == 2) continue;
    for (int k = 0; k < net.nodes[n].degree; ++k)
      if (!net.segments[net.nodes[n].segments[k]].visited) walk_curve(net, n, net.nodes[n].segments[k], false, curves);
  }
  for (int n = 0; n < net.num_edge_nodes; ++n)
    if (net.nodes[n].degree == 2 && !net.segments[net.nodes[n].segments[0]].visited)
      walk_curve(net, n, net.nodes[n].segments[0], true, curves);
}

// Orders the curves by their smallest crossed edge, ties in walk order.
void sort_curves(std::vector<Curve>& curves) {
  auto smallest_edge = [](const Curve& c) {
    int e = INT_MAX;
    for (const auto& p : c.points)
      if (p.edge >= 0) e = std::min(e, p.edge);
    return e;
  };
  std::stable_sort(curves.begin(), curves.end(),
                   [&](const Curve& x, const Curve& y) { return smallest_edge(x) < smallest_edge(y); });
}

}  // namespace

ZeroLevelSet extract_zero_level_set(const Vertices& V, const Faces& F, const MeshTopology& t,
                                    const IntVector& vertex_labels, const std::function<double(int, int)>& phi,
                                    const std::vector<int>* vertices) {
  if (vertex_labels.size() != t.num_vertices)
    throw std::invalid_argument("extract_zero_level_set: vertex_labels must have one entry per vertex");
  Network net;
  net.crossed_edges = find_crossed_edges(t, vertex_labels, vertices);
  net.nodes.reserve(net.crossed_edges.size());
  for (int e : net.crossed_edges) net.nodes.push_back(edge_node_at(V, F, t, vertex_labels, phi, e));
  net.num_edge_nodes = static_cast<int>(net.nodes.size());
  const std::vector<int> junction_faces = connect_two_phase_faces(t, net);
  ZeroLevelSet result;
  add_junctions(V, F, t, vertex_labels, phi, junction_faces, net, result.junctions);
  walk_network(net, result.curves);
  sort_curves(result.curves);
  return result;
}

double curve_length(const Curve& curve) {
  double length = 0;
  for (size_t i = 1; i < curve.points.size(); ++i) length += (curve.points[i].xyz - curve.points[i - 1].xyz).norm();
  if (curve.closed && curve.points.size() > 2) length += (curve.points.front().xyz - curve.points.back().xyz).norm();
  return length;
}

}  // namespace segrefine
