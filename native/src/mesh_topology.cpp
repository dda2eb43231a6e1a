#include "segrefine/mesh_topology.h"

#include <algorithm>
#include <Eigen/Geometry>
#include <cmath>
#include <numeric>
#include <sstream>
#include <stdexcept>
#include <unordered_map>

namespace segrefine {
namespace {

[[noreturn]] void reject(const std::string& message) { throw std::invalid_argument(message); }

std::uint64_t edge_key(int a, int b) {
  if (a > b) std::swap(a, b);
  return (static_cast<std::uint64_t>(a) << 32) | static_cast<std::uint32_t>(b);
}

void check_geometry(const Vertices& V, const Faces& F) {
  if (V.rows() == 0) reject("mesh has no vertices");
  if (F.rows() == 0) reject("mesh has no faces");
  for (Eigen::Index i = 0; i < V.rows(); ++i)
    if (!V.row(i).allFinite()) {
      std::ostringstream s;
      s << "vertex " << i << " has a non-finite coordinate (" << V(i, 0) << ", " << V(i, 1) << ", " << V(i, 2) << ")";
      reject(s.str());
    }
  // Zero area is relative to the mesh scale, so a tiny but valid mesh is not rejected.
  const double scale = (V.colwise().maxCoeff() - V.colwise().minCoeff()).norm();
  const double area_floor = 1e-14 * scale * scale;
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    for (int k = 0; k < 3; ++k)
      if (F(f, k) < 0 || F(f, k) >= V.rows()) {
        std::ostringstream s;
        s << "face " << f << " refers to vertex " << F(f, k) << ", outside 0.." << V.rows() - 1;
        reject(s.str());
      }
    if (F(f, 0) == F(f, 1) || F(f, 1) == F(f, 2) || F(f, 0) == F(f, 2)) {
      std::ostringstream s;
      s << "face " << f << " repeats a vertex (" << F(f, 0) << ", " << F(f, 1) << ", " << F(f, 2) << ")";
      reject(s.str());
    }
    const Vec3 a = V.row(F(f, 0)), b = V.row(F(f, 1)), c = V.row(F(f, 2));
    if (0.5 * (b - a).cross(c - a).norm() <= area_floor) {
      std::ostringstream s;
      s << "face " << f << " has zero area";
      reject(s.str());
    }
  }
}

// Faces around v must be one fan: connected through edges incident to v.
void check_vertex_fan(const MeshTopology& t, const Faces& F, int v) {
  const auto& faces = t.vertex_faces[v];
  if (faces.empty()) {
    std::ostringstream s;
    s << "vertex " << v << " is not used by any face";
    reject(s.str());
  }
  std::vector<int> parent(faces.size());
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](int i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  };
  std::unordered_map<int, int> first_face_of_edge;
  for (size_t i = 0; i < faces.size(); ++i)
    for (int k = 0; k < 3; ++k) {
      const int w = F(faces[i], k);
      if (w == v) continue;
      auto [it, inserted] = first_face_of_edge.emplace(w, static_cast<int>(i));
      if (!inserted) parent[find(static_cast<int>(i))] = find(it->second);
    }
  const int root = find(0);
  for (size_t i = 1; i < faces.size(); ++i)
    if (find(static_cast<int>(i)) != root) {
      std::ostringstream s;
      s << "vertex " << v << " is non-manifold: its faces form more than one fan";
      reject(s.str());
    }
}

}  // namespace

int MeshTopology::edge_between(int a, int b) const {
  for (int f : vertex_faces[a])
    for (int k = 0; k < 3; ++k) {
      const int e = face_edges(f, k);
      if ((edges(e, 0) == a && edges(e, 1) == b) || (edges(e, 0) == b && edges(e, 1) == a)) return e;
    }
  return -1;
}

MeshTopology build_topology(const Vertices& V, const Faces& F) {
  check_geometry(V, F);
  MeshTopology t;
  t.num_vertices = static_cast<int>(V.rows());
  t.num_faces = static_cast<int>(F.rows());
  t.face_edges.resize(F.rows(), 3);

  std::unordered_map<std::uint64_t, int> edge_ids;
  edge_ids.reserve(F.rows() * 2);
  std::vector<std::array<int, 2>> edges, edge_faces;
  edges.reserve(F.rows() * 3 / 2 + 8);
  edge_faces.reserve(F.rows() * 3 / 2 + 8);
  for (int f = 0; f < t.num_faces; ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = F(f, k), b = F(f, (k + 1) % 3);
      auto [it, inserted] = edge_ids.emplace(edge_key(a, b), static_cast<int>(edges.size()));
      if (inserted) {
        edges.push_back({std::min(a, b), std::max(a, b)});
        edge_faces.push_back({f, -1});
      } else {
        auto& ef = edge_faces[it->second];
        if (ef[1] != -1 || ef[0] == f) {
          std::ostringstream s;
          s << "edge (" << std::min(a, b) << ", " << std::max(a, b) << ") is non-manifold: faces " << ef[0] << ", "
            << ef[1] << " and " << f << " share it";
          reject(s.str());
        }
        ef[1] = f;
      }
      t.face_edges(f, k) = it->second;
    }
  t.edges.resize(static_cast<Eigen::Index>(edges.size()), 2);
  t.edge_faces.resize(static_cast<Eigen::Index>(edges.size()), 2);
  for (size_t e = 0; e < edges.size(); ++e) {
    t.edges.row(e) << edges[e][0], edges[e][1];
    t.edge_faces.row(e) << edge_faces[e][0], edge_faces[e][1];
  }

  t.vertex_faces.assign(t.num_vertices, {});
  for (int f = 0; f < t.num_faces; ++f)
    for (int k = 0; k < 3; ++k) t.vertex_faces[F(f, k)].push_back(f);
  t.vertex_neighbors.assign(t.num_vertices, {});
  t.is_boundary_vertex.assign(t.num_vertices, 0);
  for (size_t e = 0; e < edges.size(); ++e) {
    t.vertex_neighbors[edges[e][0]].push_back(edges[e][1]);
    t.vertex_neighbors[edges[e][1]].push_back(edges[e][0]);
    if (edge_faces[e][1] == -1) t.is_boundary_vertex[edges[e][0]] = t.is_boundary_vertex[edges[e][1]] = 1;
  }
  for (auto& n : t.vertex_neighbors) std::sort(n.begin(), n.end());
  for (int v = 0; v < t.num_vertices; ++v) check_vertex_fan(t, F, v);
  return t;
}

std::vector<int> k_ring(const MeshTopology& topology, const std::vector<int>& seeds, int k) {
  std::vector<int> depth(topology.num_vertices, -1);
  std::vector<int> ring;
  for (int s : seeds)
    if (depth[s] < 0) {
      depth[s] = 0;
      ring.push_back(s);
    }
  for (size_t head = 0; head < ring.size(); ++head) {
    const int v = ring[head];
    if (depth[v] == k) continue;
    for (int w : topology.vertex_neighbors[v])
      if (depth[w] < 0) {
        depth[w] = depth[v] + 1;
        ring.push_back(w);
      }
  }
  std::sort(ring.begin(), ring.end());
  return ring;
}

}  // namespace segrefine
