// The labels of the cut mesh: its regions (faces joined across every edge that is not a curve edge), each labelled by
// the input vertices inside it or, without one, across a curve; and the curve edges that end up between two labels.
#include <algorithm>
#include <climits>
#include <stdexcept>
#include <string>
#include <tuple>
#include <utility>

#include "cut_internal.h"

namespace segrefine {
namespace cut_detail {
namespace {

// A curve edge of the cut mesh, with the labels on either side.
struct CurveEdge {
  std::pair<int, int> key;
  int label_a, label_b;
};

// The cut mesh's edges along the pieces, sorted by key, without repeats: a piece along an input edge covers the
// stretch of the edge's chain between its ends.
std::vector<CurveEdge> curve_edges_of(const MeshTopology& t, const std::vector<Piece>& pieces, const KeptNodes& kept) {
  std::vector<CurveEdge> curve_edges;
  for (const auto& p : pieces) {
    const int u = kept.new_id[p.u], w = kept.new_id[p.w];
    if (p.face >= 0) {
      curve_edges.push_back({{std::min(u, w), std::max(u, w)}, p.label_a, p.label_b});
      continue;
    }
    const auto chain = kept.edge_chain(t, p.edge);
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
  return curve_edges;
}

// The index of the curve edge with this key, -1 if it is no curve edge.
int find_curve_edge(const std::vector<CurveEdge>& curve_edges, const std::pair<int, int>& key) {
  const auto it = std::lower_bound(curve_edges.begin(), curve_edges.end(), key,
                                   [](const CurveEdge& x, const std::pair<int, int>& k) { return x.key < k; });
  return it != curve_edges.end() && it->key == key ? static_cast<int>(it - curve_edges.begin()) : -1;
}

// The regions as sets of faces, and the faces on either side of each curve edge: (face, face, curve edge index).
struct Regions {
  UnionFind sets;
  std::vector<std::tuple<int, int, int>> across;
};

// Joins the faces across every edge that is not a curve edge.
Regions join_regions(const CutFaces& cut, const std::vector<CurveEdge>& curve_edges) {
  const int num_faces = static_cast<int>(cut.faces.size());
  std::vector<std::pair<std::pair<int, int>, int>> face_edges;
  face_edges.reserve(3 * num_faces);
  for (int f = 0; f < num_faces; ++f)
    for (int k = 0; k < 3; ++k) {
      const int u = cut.faces[f][k], w = cut.faces[f][(k + 1) % 3];
      face_edges.push_back({{std::min(u, w), std::max(u, w)}, f});
    }
  std::sort(face_edges.begin(), face_edges.end());
  Regions regions{UnionFind(num_faces), {}};
  for (size_t k = 0; k + 1 < face_edges.size(); ++k) {
    if (face_edges[k].first != face_edges[k + 1].first) continue;
    const int ce = find_curve_edge(curve_edges, face_edges[k].first);
    if (ce >= 0)
      regions.across.emplace_back(face_edges[k].second, face_edges[k + 1].second, ce);
    else
      regions.sets.unite(face_edges[k].second, face_edges[k + 1].second);
  }
  return regions;
}

// The label of each region (by its root) from its input vertices off the curves, INT_MIN where it has none. A vertex
// a curve point was snapped to does not vote even if its pieces collapsed: the segment it carried was thinner than
// the tolerance and vanished.
std::vector<int> vote_region_labels(const CurveNetwork& net, const CutFaces& cut, const IntVector& vertex_labels,
                                    Regions& regions) {
  const int n = static_cast<int>(vertex_labels.size()), num_faces = static_cast<int>(cut.faces.size());
  std::vector<char> on_curve(n, 0);
  for (int v = 0; v < n; ++v) on_curve[v] = net.degree[v] > 0;
  for (int node : net.node_of)
    if (node < n) on_curve[node] = 1;
  std::vector<int> region_label(num_faces, INT_MIN), region_witness(num_faces, -1);
  for (int f = 0; f < num_faces; ++f)
    for (int v : cut.faces[f]) {
      if (v >= n || on_curve[v]) continue;
      const int r = regions.sets.find(f);
      if (region_label[r] == INT_MIN) {
        region_label[r] = vertex_labels[v], region_witness[r] = v;
      } else if (region_label[r] != vertex_labels[v]) {
        throw std::invalid_argument("cut: the curves do not separate the labels: vertices " +
                                    std::to_string(region_witness[r]) + " (label " + std::to_string(region_label[r]) +
                                    ") and " + std::to_string(v) + " (label " + std::to_string(vertex_labels[v]) +
                                    ") lie in one region");
      }
    }
  return region_label;
}

// Regions without a label take the other label of a curve edge they share with a labelled region, until none changes.
void infer_region_labels(const std::vector<CurveEdge>& curve_edges, Regions& regions, std::vector<int>& region_label) {
  for (bool changed = true; changed;) {
    changed = false;
    for (const auto& [f0, f1, index] : regions.across) {
      const CurveEdge& ce = curve_edges[index];
      const int r0 = regions.sets.find(f0), r1 = regions.sets.find(f1);
      for (const auto& [known, unknown] : {std::make_pair(r0, r1), std::make_pair(r1, r0)}) {
        if (region_label[known] == INT_MIN || region_label[unknown] != INT_MIN) continue;
        if (region_label[known] == ce.label_a)
          region_label[unknown] = ce.label_b, changed = true;
        else if (region_label[known] == ce.label_b)
          region_label[unknown] = ce.label_a, changed = true;
      }
    }
  }
}

}  // namespace

void label_regions(const MeshTopology& t, const CurveNetwork& net, const KeptNodes& kept, const CutFaces& cut,
                   const IntVector& vertex_labels, CutResult& result) {
  const std::vector<CurveEdge> curve_edges = curve_edges_of(t, net.pieces, kept);
  Regions regions = join_regions(cut, curve_edges);
  std::vector<int> region_label = vote_region_labels(net, cut, vertex_labels, regions);
  infer_region_labels(curve_edges, regions, region_label);
  const int num_faces = static_cast<int>(cut.faces.size());
  result.face_labels.resize(num_faces);
  for (int f = 0; f < num_faces; ++f) {
    const int label = region_label[regions.sets.find(f)];
    if (label == INT_MIN)
      throw std::invalid_argument("cut: the region of face " + std::to_string(f) + " (in input face " +
                                  std::to_string(cut.parents[f]) +
                                  ") holds no input vertex and its label cannot be inferred");
    result.face_labels[f] = label;
  }
  // The curve edges that separate two labels (a piece left between faces of one label, where snapping merged a
  // sliver's two sides, cuts nothing).
  std::vector<char> separates(curve_edges.size(), 0);
  for (const auto& [f0, f1, index] : regions.across)
    separates[index] = result.face_labels[f0] != result.face_labels[f1];
  std::vector<std::pair<int, int>> kept_edges;
  for (size_t k = 0; k < curve_edges.size(); ++k)
    if (separates[k]) kept_edges.push_back(curve_edges[k].key);
  result.curve_edges.resize(static_cast<Eigen::Index>(kept_edges.size()), 2);
  for (size_t k = 0; k < kept_edges.size(); ++k) result.curve_edges.row(k) << kept_edges[k].first, kept_edges[k].second;
}

}  // namespace cut_detail
}  // namespace segrefine
