#include "segrefine/boundary_search.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <map>
#include <queue>

#include "segrefine/max_flow.h"

namespace segrefine {
namespace {

struct Tube {
  int a = 0, b = 0;
  double lambda = 0;
  std::vector<int> faces;  // faces labelled a or b in the input whose corners are all within the half-width
};

// Multi-source Dijkstra over the edge graph, through the edges `walk(e)` accepts, up to `limit`: distance(v) for
// every vertex reached (listed in `reached`). `distance` is #V, +inf on entry; the caller restores it. A path along
// edges overestimates the geodesic distance by at most 2/sqrt(3) on a regular triangulation, so tubes are at worst
// that much narrower than their half-width.
template <typename Walk>
void edge_distances(const Vertices& V, const MeshTopology& t, const std::vector<int>& seeds, double limit,
                    const Walk& walk, Vector& distance, std::vector<int>& reached) {
  using Entry = std::pair<double, int>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> heap;
  reached.clear();
  for (int v : seeds)
    if (distance(v) > 0) {
      distance(v) = 0;
      reached.push_back(v);
      heap.push({0.0, v});
    }
  while (!heap.empty()) {
    const auto [d, v] = heap.top();
    heap.pop();
    if (d > distance(v)) continue;
    for (int w : t.vertex_neighbors[v]) {
      const double next = d + (V.row(v) - V.row(w)).norm();
      if (next > limit || next >= distance(w) || !walk(t.edge_between(v, w))) continue;
      if (!std::isfinite(distance(w))) reached.push_back(w);
      distance(w) = next;
      heap.push({next, w});
    }
  }
}

// Depth of each label: the largest distance of its vertices from the vertices it shares with another label.
std::map<int, double> segment_depths(const Vertices& V, const Faces& F, const MeshTopology& t,
                                     const IntVector& face_labels) {
  const int kShared = -3, kUnseen = -2;
  IntVector vertex_label = IntVector::Constant(t.num_vertices, kUnseen);
  for (int f = 0; f < t.num_faces; ++f)
    for (int k = 0; k < 3; ++k) {
      int& l = vertex_label(F(f, k));
      l = l == kUnseen ? face_labels(f) : (l == face_labels(f) ? l : kShared);
    }
  std::vector<int> seeds, reached;
  for (int v = 0; v < t.num_vertices; ++v)
    if (vertex_label(v) == kShared) seeds.push_back(v);
  // Two vertices inside different labels are never adjacent, so the walk needs no filter to stay in each label.
  Vector distance = Vector::Constant(t.num_vertices, INFINITY);
  edge_distances(
      V, t, seeds, INFINITY, [](int) { return true; }, distance, reached);
  std::map<int, double> depth;
  for (int v : reached)
    if (vertex_label(v) >= 0) depth[vertex_label(v)] = std::max(depth[vertex_label(v)], distance(v));
  return depth;
}

}  // namespace

SearchResult search_boundaries(const Vertices& V, const Faces& F, const MeshTopology& t, const IntVector& face_labels,
                               const Vector& g, const SearchOptions& options) {
  // The limits of width and fidelity are validate()'s (options_schema.h); refine() resolves an automatic fidelity.
  if (!options.fidelity) throw std::invalid_argument("search_boundaries needs a fidelity");
  SearchResult result;
  result.face_labels = face_labels;
  if (options.width == 0) return result;

  Vector face_area(t.num_faces);
  std::map<int, double> label_area;
  for (int f = 0; f < t.num_faces; ++f) {
    const Vec3 p0 = V.row(F(f, 0)), p1 = V.row(F(f, 1)), p2 = V.row(F(f, 2));
    face_area(f) = 0.5 * (p1 - p0).cross(p2 - p0).norm();
    label_area[face_labels(f)] += face_area(f);
  }
  Vector edge_cost(t.edges.rows());
  for (Eigen::Index e = 0; e < t.edges.rows(); ++e) {
    const int u = t.edges(e, 0), v = t.edges(e, 1);
    edge_cost(e) = (V.row(u) - V.row(v)).norm() * 0.5 * (g(u) + g(v));
  }
  const double h = mean_edge_length(V, t);

  // The labelled boundaries of the input and the vertices on them.
  std::map<std::pair<int, int>, std::vector<int>> seeds;
  for (Eigen::Index e = 0; e < t.edges.rows(); ++e) {
    const int f0 = t.edge_faces(e, 0), f1 = t.edge_faces(e, 1);
    if (f1 < 0) continue;
    const int la = face_labels(f0), lb = face_labels(f1);
    if (la == lb || la < 0 || lb < 0) continue;
    auto& s = seeds[{std::min(la, lb), std::max(la, lb)}];
    s.push_back(t.edges(e, 0));
    s.push_back(t.edges(e, 1));
  }

  // A tube stops kCoreRings short of a segment's depth, so every segment deeper than the vanishing depth keeps a
  // core the search and the flow cannot take: only small segments may vanish.
  std::map<int, double> depth = segment_depths(V, F, t, face_labels);
  double mesh_area = 0;
  for (const auto& [label, area] : label_area) mesh_area += area;
  const double vanishing = std::max(kVanishingDepth * std::sqrt(mesh_area), kVanishingDepthRings * h);
  auto reach_into = [&](int label, double width) {
    const double d = depth.count(label) ? depth[label] : 0.0;
    return d > vanishing ? std::min(width, d - kCoreRings * h) : width;
  };

  result.free_vertices.assign(t.num_vertices, 0);
  result.fidelity_rate.setZero(t.num_vertices);
  Vector distance = Vector::Constant(t.num_vertices, INFINITY);
  std::vector<int> reached;
  std::vector<Tube> tubes;
  for (const auto& [pair, pair_seeds] : seeds) {
    Tube tube;
    tube.a = pair.first;
    tube.b = pair.second;
    const double width =
        std::max(options.width * std::sqrt(std::min(label_area[tube.a], label_area[tube.b])), kMinimumTubeRings * h);
    tube.lambda = *options.fidelity / width;
    const double reach_a = reach_into(tube.a, width), reach_b = reach_into(tube.b, width);
    auto in_pair = [&](int e) {
      for (int k = 0; k < 2; ++k) {
        const int f = t.edge_faces(e, k);
        if (f >= 0 && (face_labels(f) == tube.a || face_labels(f) == tube.b)) return true;
      }
      return false;
    };
    edge_distances(V, t, pair_seeds, std::max(reach_a, reach_b), in_pair, distance, reached);
    for (int v : reached)
      for (int f : t.vertex_faces[v]) {
        const int l = face_labels(f);
        const double reach = l == tube.a ? reach_a : reach_b;
        if ((l == tube.a || l == tube.b) && distance(F(f, 0)) <= reach && distance(F(f, 1)) <= reach &&
            distance(F(f, 2)) <= reach) {
          tube.faces.push_back(f);
          for (int k = 0; k < 3; ++k) {
            result.free_vertices[F(f, k)] = 1;
            result.fidelity_rate(F(f, k)) = std::max(result.fidelity_rate(F(f, k)), tube.lambda);
          }
        }
      }
    for (int v : reached) distance(v) = INFINITY;
    std::sort(tube.faces.begin(), tube.faces.end());
    tube.faces.erase(std::unique(tube.faces.begin(), tube.faces.end()), tube.faces.end());
    tubes.push_back(std::move(tube));
  }
  result.tubes = static_cast<int>(tubes.size());

  // Swap moves (each tube's two labels exchange faces by a minimum cut) until no face changes: every move lowers J.
  // A tube's cut depends only on the labels in and next to its tube, so a later sweep solves it again only if
  // another tube changed a face there since (its own changes leave its problem as it was).
  IntVector& labels = result.face_labels;
  std::vector<int> node(t.num_faces, -1), changed_by(t.num_faces, -1);
  std::vector<long> changed_at(t.num_faces, -1), solved_at(tubes.size(), -1);
  long clock = 0;
  auto touched_by_others = [&](size_t k) {
    for (int f : tubes[k].faces) {
      if (changed_at[f] > solved_at[k] && changed_by[f] != static_cast<int>(k)) return true;
      for (int c = 0; c < 3; ++c) {
        const int e = t.face_edges(f, c);
        for (int s = 0; s < 2; ++s) {
          const int g = t.edge_faces(e, s);
          if (g >= 0 && changed_at[g] > solved_at[k] && changed_by[g] != static_cast<int>(k)) return true;
        }
      }
    }
    return false;
  };
  for (int sweep = 0; sweep < kMaxSearchSweeps; ++sweep) {
    ++result.sweeps;
    int changed = 0;
    for (size_t k = 0; k < tubes.size(); ++k) {
      const Tube& tube = tubes[k];
      if (sweep > 0 && !touched_by_others(k)) continue;
      std::vector<int> faces;
      for (int f : tube.faces)
        if (labels(f) == tube.a || labels(f) == tube.b) {
          node[f] = static_cast<int>(faces.size());
          faces.push_back(f);
        }
      MinCut cut(static_cast<int>(faces.size()));
      for (size_t i = 0; i < faces.size(); ++i) {
        const int f = faces[i];
        for (int k = 0; k < 3; ++k) {
          const int e = t.face_edges(f, k);
          const int other = t.edge_faces(e, 0) == f ? t.edge_faces(e, 1) : t.edge_faces(e, 0);
          if (other < 0) continue;
          if (node[other] >= 0) {
            if (other > f) cut.add_link(static_cast<int>(i), node[other], edge_cost(e));
          } else if (labels(other) == tube.a) {
            cut.add_source(static_cast<int>(i), edge_cost(e));
          } else if (labels(other) == tube.b) {
            cut.add_sink(static_cast<int>(i), edge_cost(e));
          }
        }
        if (face_labels(f) == tube.a) cut.add_source(static_cast<int>(i), tube.lambda * face_area(f));
        if (face_labels(f) == tube.b) cut.add_sink(static_cast<int>(i), tube.lambda * face_area(f));
      }
      cut.solve();
      solved_at[k] = ++clock;
      for (size_t i = 0; i < faces.size(); ++i) {
        const int f = faces[i];
        const int label = cut.on_source_side(static_cast<int>(i)) ? tube.a : tube.b;
        if (label != labels(f)) {
          ++changed;
          changed_by[f] = static_cast<int>(k);
          changed_at[f] = clock;
        }
        labels(f) = label;
        node[f] = -1;
      }
    }
    if (changed == 0) break;
  }
  return result;
}

}  // namespace segrefine
