#include "segrefine/mesh_topology.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>
#include <stdexcept>

namespace segrefine {
namespace {

[[noreturn]] void reject(const std::string& message) { throw std::invalid_argument(message); }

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
void check_vertex_fan(const MeshTopology& t, const Faces& F, int v, FanWalk& walk) {
  if (t.vertex_faces[v].empty()) {
    std::ostringstream s;
    s << "vertex " << v << " is not used by any face";
    reject(s.str());
  }
  if (walk(t, F, v) != t.vertex_faces[v].size()) {
    std::ostringstream s;
    s << "vertex " << v << " is non-manifold: its faces form more than one fan";
    reject(s.str());
  }
}

// Rows of a CSR from their sizes: offsets only, indices sized but not filled.
Adjacency rows_of_size(const std::vector<int>& count) {
  Adjacency a;
  a.offsets.resize(count.size() + 1);
  a.offsets[0] = 0;
  std::partial_sum(count.begin(), count.end(), a.offsets.begin() + 1);
  a.indices.resize(a.offsets.back());
  return a;
}

// Ends (smaller, larger) of half-edge `slot` = 3 f + k, from F(f, k) to F(f, (k + 1) % 3).
std::array<int, 2> half_edge(const Faces& F, int slot) {
  const int a = F(slot / 3, slot % 3), b = F(slot / 3, (slot % 3 + 1) % 3);
  return {std::min(a, b), std::max(a, b)};
}

// Half-edge slots bucketed by their smaller vertex, each bucket in slot order (a stable counting sort), with each
// entry's larger vertex alongside (so matching an edge reads no face).
struct HalfEdgeBuckets {
  Adjacency slots;
  std::vector<int> larger;  // parallel to slots.indices
};

HalfEdgeBuckets half_edges_by_smaller_vertex(const Faces& F, int num_vertices) {
  const int slots = 3 * static_cast<int>(F.rows());
  std::vector<int> count(num_vertices, 0);
  for (int s = 0; s < slots; ++s) ++count[half_edge(F, s)[0]];
  HalfEdgeBuckets buckets{rows_of_size(count), std::vector<int>(slots)};
  std::vector<int>& fill = count;
  std::copy(buckets.slots.offsets.begin(), buckets.slots.offsets.end() - 1, fill.begin());
  for (int s = 0; s < slots; ++s) {
    const auto [lo, hi] = half_edge(F, s);
    buckets.larger[fill[lo]] = hi;
    buckets.slots.indices[fill[lo]++] = s;
  }
  return buckets;
}

// Edges numbered in order of first appearance in F (face by face, corner by corner): an edge's first half-edge is
// the first match in its bucket, no hash table, no allocation per edge. A small bucket is scanned for each of its
// half-edges; a bucket of more than kScannedBucket (a vertex of high valence: a disc's centre in a fan of 20000
// faces) marks each larger vertex's first slot once, so the whole stays O(slots).
void build_edges(const Faces& F, MeshTopology& t) {
  constexpr int kScannedBucket = 32;
  const int slots = 3 * t.num_faces;
  const HalfEdgeBuckets buckets = half_edges_by_smaller_vertex(F, t.num_vertices);
  const auto& offsets = buckets.slots.offsets;
  t.face_edges.resize(t.num_faces, 3);
  int* edge_of_slot = t.face_edges.data();  // row-major: slot 3f + k is face_edges(f, k)
  std::vector<int> first_of;                // of a large bucket's slots; -1 per larger vertex between buckets
  for (int lo = 0; lo < t.num_vertices; ++lo) {
    if (offsets[lo + 1] - offsets[lo] <= kScannedBucket) continue;
    if (first_of.empty()) first_of.assign(t.num_vertices, -1);
    for (int i = offsets[lo]; i < offsets[lo + 1]; ++i) {  // in slot order: the first mark is the first slot
      int& first = first_of[buckets.larger[i]];
      if (first < 0) first = buckets.slots.indices[i];
      edge_of_slot[buckets.slots.indices[i]] = first;
    }
    for (int i = offsets[lo]; i < offsets[lo + 1]; ++i) first_of[buckets.larger[i]] = -1;
  }
  std::vector<std::array<int, 2>> edges, edge_faces;
  edges.reserve(slots / 2 + 8);
  edge_faces.reserve(slots / 2 + 8);
  for (int s = 0; s < slots; ++s) {
    const auto [lo, hi] = half_edge(F, s);
    int first = s;
    if (offsets[lo + 1] - offsets[lo] <= kScannedBucket) {
      int match = offsets[lo];  // s itself is in the bucket: the scan stops at it at the latest
      while (buckets.larger[match] != hi) ++match;
      first = buckets.slots.indices[match];
    } else {
      first = edge_of_slot[s];  // marked above (an earlier first slot holds its edge's number by now)
    }
    const int f = s / 3;
    if (first == s) {
      edge_of_slot[s] = static_cast<int>(edges.size());
      edges.push_back({lo, hi});
      edge_faces.push_back({f, -1});
      continue;
    }
    const int e = edge_of_slot[s] = edge_of_slot[first];
    auto& ef = edge_faces[e];
    if (ef[1] != -1 || ef[0] == f) {
      std::ostringstream msg;
      msg << "edge (" << lo << ", " << hi << ") is non-manifold: faces " << ef[0] << ", " << ef[1] << " and " << f
          << " share it";
      reject(msg.str());
    }
    ef[1] = f;
  }
  using Pairs = Eigen::Map<const decltype(t.edges)>;
  t.edges = Pairs(edges.data()->data(), static_cast<Eigen::Index>(edges.size()), 2);
  t.edge_faces = Pairs(edge_faces.data()->data(), static_cast<Eigen::Index>(edge_faces.size()), 2);
}

void build_vertex_faces(const Faces& F, MeshTopology& t) {
  std::vector<int> count(t.num_vertices, 0);
  for (int f = 0; f < t.num_faces; ++f)
    for (int k = 0; k < 3; ++k) ++count[F(f, k)];
  t.vertex_faces = rows_of_size(count);
  std::vector<int>& fill = count;
  std::copy(t.vertex_faces.offsets.begin(), t.vertex_faces.offsets.end() - 1, fill.begin());
  for (int f = 0; f < t.num_faces; ++f)
    for (int k = 0; k < 3; ++k) t.vertex_faces.indices[fill[F(f, k)]++] = f;
}

void build_vertex_neighbors(MeshTopology& t) {
  std::vector<int> count(t.num_vertices, 0);
  t.is_boundary_vertex.assign(t.num_vertices, 0);
  for (Eigen::Index e = 0; e < t.edges.rows(); ++e) {
    ++count[t.edges(e, 0)];
    ++count[t.edges(e, 1)];
    if (t.edge_faces(e, 1) == -1) t.is_boundary_vertex[t.edges(e, 0)] = t.is_boundary_vertex[t.edges(e, 1)] = 1;
  }
  t.vertex_neighbors = rows_of_size(count);
  auto& a = t.vertex_neighbors;
  std::vector<int>& fill = count;
  std::copy(a.offsets.begin(), a.offsets.end() - 1, fill.begin());
  for (Eigen::Index e = 0; e < t.edges.rows(); ++e) {
    a.indices[fill[t.edges(e, 0)]++] = t.edges(e, 1);
    a.indices[fill[t.edges(e, 1)]++] = t.edges(e, 0);
  }
  for (int v = 0; v < t.num_vertices; ++v)
    std::sort(a.indices.begin() + a.offsets[v], a.indices.begin() + a.offsets[v + 1]);
}

}  // namespace

int MeshTopology::edge_between(int a, int b) const {
  if (vertex_faces[a].size() > vertex_faces[b].size()) std::swap(a, b);  // scan the end with fewer faces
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
  build_edges(F, t);
  build_vertex_faces(F, t);
  build_vertex_neighbors(t);
  FanWalk walk;
  for (int v = 0; v < t.num_vertices; ++v) check_vertex_fan(t, F, v, walk);
  return t;
}

size_t FanWalk::operator()(const MeshTopology& t, const Faces& F, int v) {
  const IndexRange faces = t.vertex_faces[v];
  const size_t n = faces.size();
  corners.resize(n);
  for (size_t i = 0; i < n; ++i) {
    const int f = faces[i], k = F(f, 0) == v ? 0 : F(f, 1) == v ? 1 : 2;
    corners[i] = {F(f, k == 2 ? 0 : k + 1), F(f, k == 0 ? 2 : k - 1)};
  }
  // A wide fan (20000 faces around a disc's centre) finds the faces across each edge (v, w) in its corners sorted by
  // w, O(n log n); a small one scans all of its faces, O(n^2) but cheaper below kScannedFan.
  constexpr size_t kScannedFan = 16;
  by_corner.clear();
  if (n > kScannedFan) {
    for (size_t i = 0; i < n; ++i)
      for (int c = 0; c < 2; ++c) by_corner.push_back({corners[i][c], static_cast<int>(i)});
    std::sort(by_corner.begin(), by_corner.end());
  }
  winding.assign(n, 0);
  winding[0] = 1;
  queue.assign(1, 0);
  for (size_t head = 0; head < queue.size(); ++head) {
    const int i = queue[head];
    const int a = corners[i][0], b = corners[i][1];  // not a structured binding: the lambda below captures them
    auto visit = [&](int j) {
      if (winding[j] != 0) return;
      const auto [c, d] = corners[j];
      // Faces sharing edge (v, w) are wound alike when they traverse it in opposite directions.
      if (a == d || b == c)
        winding[j] = winding[i];
      else if (a == c || b == d)
        winding[j] = -winding[i];
      else
        return;
      queue.push_back(j);
    };
    if (n <= kScannedFan) {
      for (size_t j = 0; j < n; ++j) visit(static_cast<int>(j));
      continue;
    }
    for (const int w : {a, b})
      for (auto it = std::lower_bound(by_corner.begin(), by_corner.end(), std::array<int, 2>{w, -1});
           it != by_corner.end() && (*it)[0] == w; ++it)
        visit((*it)[1]);
  }
  return queue.size();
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

double mean_edge_length(const Vertices& V, const MeshTopology& t) {
  double sum = 0;
  for (Eigen::Index e = 0; e < t.edges.rows(); ++e) sum += (V.row(t.edges(e, 0)) - V.row(t.edges(e, 1))).norm();
  return sum / static_cast<double>(std::max<Eigen::Index>(1, t.edges.rows()));
}

}  // namespace segrefine
