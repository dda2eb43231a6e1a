// The snapping rule of cut.h: every curve point placed (rules 1 and 2) and merged with its close neighbours (rule 3)
// into the nodes of the curve network.
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "cut_internal.h"

namespace segrefine {
namespace cut_detail {
namespace {

// Where a curve point ends up after rules 1 and 2 of the snapping rule (cut.h).
struct Place {
  VertexOrigin kind = VertexOrigin::Vertex;
  int index = -1;
  double t = 0;        // Edge
  Vec3 barycentric;    // Face
  bool moved = false;  // rule 1 or 2 applied
};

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

// The ids of the places of one kind, in point order.
std::vector<int> places_of_kind(const std::vector<Place>& places, VertexOrigin kind) {
  std::vector<int> ids;
  for (size_t p = 0; p < places.size(); ++p)
    if (places[p].kind == kind) ids.push_back(static_cast<int>(p));
  return ids;
}

// Makes the members of a cluster one node at their mean (t or barycentric coordinates).
void close_cluster(const std::vector<Place>& places, const std::vector<int>& members, VertexOrigin kind,
                   CurveNetwork& net) {
  Node node;
  node.kind = kind;
  node.index = places[members[0]].index;
  for (int p : members) node.t += places[p].t, node.barycentric += places[p].barycentric;
  node.t /= members.size();
  node.barycentric /= static_cast<double>(members.size());
  const int id = static_cast<int>(net.nodes.size());
  for (int p : members) {
    net.node_of[p] = id;
    const bool same = kind == VertexOrigin::Edge ? places[p].t == node.t : places[p].barycentric == node.barycentric;
    if (!same && !places[p].moved) ++net.snapped;
  }
  net.nodes.push_back(node);
}

// Rule 3 on the edges: each edge's points in t order, consecutive ones closer than d in one cluster.
void cluster_edge_points(const Vertices& V, const MeshTopology& t, const std::vector<Place>& places, double distance,
                         CurveNetwork& net) {
  std::vector<int> order = places_of_kind(places, VertexOrigin::Edge);
  std::sort(order.begin(), order.end(), [&](int x, int y) {
    return std::make_pair(places[x].index, places[x].t) < std::make_pair(places[y].index, places[y].t);
  });
  for (size_t k = 0; k < order.size();) {
    std::vector<int> members = {order[k]};
    const int e = places[members[0]].index;
    const double length = (V.row(t.edges(e, 1)) - V.row(t.edges(e, 0))).norm();
    for (++k; k < order.size() && places[order[k]].index == e &&
              (places[order[k]].t - places[order[k - 1]].t) * length < distance;
         ++k)
      members.push_back(order[k]);
    close_cluster(places, members, VertexOrigin::Edge, net);
  }
}

// Rule 3 inside the faces: each point joins the first cluster of its face whose first point is closer than d.
void cluster_face_points(const Vertices& V, const Faces& F, const std::vector<Place>& places, double distance,
                         CurveNetwork& net) {
  std::vector<int> order = places_of_kind(places, VertexOrigin::Face);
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
      auto near = [&](const std::vector<int>& c) { return (position(c[0]) - x).norm() < distance; };
      const auto it = std::find_if(clusters.begin(), clusters.end(), near);
      if (it == clusters.end())
        clusters.push_back({order[q]});
      else
        it->push_back(order[q]);
    }
    for (const auto& c : clusters) close_cluster(places, c, VertexOrigin::Face, net);
    k = end;
  }
}

}  // namespace

CurveNetwork snap_curve_points(const Vertices& V, const Faces& F, const MeshTopology& t,
                               const std::vector<Curve>& curves, double snap_distance) {
  CurveNetwork net;
  // Rules 1 and 2, point by point (raw points numbered curve by curve).
  std::vector<Place> places;
  net.curve_begin = {0};
  for (size_t c = 0; c < curves.size(); ++c) {
    for (size_t i = 0; i < curves[c].points.size(); ++i)
      places.push_back(place_point(curves[c].points[i], V, F, t, snap_distance, point_name(c, i)));
    net.curve_begin.push_back(places.size());
  }
  // Rule 3 and the nodes: input vertices keep their ids, then edge clusters by edge and t, then face clusters.
  net.nodes.resize(t.num_vertices);
  for (int v = 0; v < t.num_vertices; ++v) net.nodes[v].index = v;
  net.node_of.assign(places.size(), -1);
  for (size_t p = 0; p < places.size(); ++p) {
    if (places[p].kind == VertexOrigin::Vertex) net.node_of[p] = places[p].index;
    if (places[p].moved) ++net.snapped;
  }
  cluster_edge_points(V, t, places, snap_distance, net);
  cluster_face_points(V, F, places, snap_distance, net);
  return net;
}

}  // namespace cut_detail
}  // namespace segrefine
