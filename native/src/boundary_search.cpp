#include "segrefine/boundary_search.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <map>
#include <queue>
#include <set>

#include "segrefine/face_links.h"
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

// Every vertex's distance from its label's boundary (the vertices it shares with another label) and its label
// (kShared on a boundary), and each label's depth: the largest of those distances.
constexpr int kShared = -3, kUnseen = -2;
struct Depths {
  Vector distance;
  IntVector vertex_label;
  std::map<int, double> depth;
};

Depths segment_depths(const Vertices& V, const Faces& F, const MeshTopology& t, const IntVector& face_labels) {
  Depths out;
  IntVector& vertex_label = out.vertex_label;
  vertex_label = IntVector::Constant(t.num_vertices, kUnseen);
  for (int f = 0; f < t.num_faces; ++f)
    for (int k = 0; k < 3; ++k) {
      int& l = vertex_label(F(f, k));
      l = l == kUnseen ? face_labels(f) : (l == face_labels(f) ? l : kShared);
    }
  std::vector<int> seeds, reached;
  for (int v = 0; v < t.num_vertices; ++v)
    if (vertex_label(v) == kShared) seeds.push_back(v);
  // Two vertices inside different labels are never adjacent, so the walk needs no filter to stay in each label.
  out.distance = Vector::Constant(t.num_vertices, INFINITY);
  edge_distances(
      V, t, seeds, INFINITY, [](int) { return true; }, out.distance, reached);
  for (int v : reached)
    if (vertex_label(v) >= 0) out.depth[vertex_label(v)] = std::max(out.depth[vertex_label(v)], out.distance(v));
  return out;
}

// The input's areas: per face, and per label.
struct Areas {
  Vector face;
  std::map<int, double> label;
  double mesh = 0;
};

Areas areas_of(const Vertices& V, const Faces& F, const MeshTopology& t, const IntVector& face_labels) {
  Areas a;
  a.face.resize(t.num_faces);
  for (int f = 0; f < t.num_faces; ++f) {
    const Vec3 p0 = V.row(F(f, 0)), p1 = V.row(F(f, 1)), p2 = V.row(F(f, 2));
    a.face(f) = 0.5 * (p1 - p0).cross(p2 - p0).norm();
    a.label[face_labels(f)] += a.face(f);
  }
  for (const auto& [label, area] : a.label) a.mesh += area;
  return a;
}

// The labelled boundaries of the input (label pairs, smaller first) and the vertices on each.
std::map<std::pair<int, int>, std::vector<int>> interface_vertices(const MeshTopology& t,
                                                                   const IntVector& face_labels) {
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
  return seeds;
}

// One tube per labelled boundary, marking its vertices free in `result` with the tube's lambda as fidelity rate
// (without confine_flow, every vertex outside the cores, with the largest lambda of its segment's tubes).
std::vector<Tube> build_tubes(const Vertices& V, const Faces& F, const MeshTopology& t, const IntVector& face_labels,
                              const Areas& area, double h, const SearchOptions& options, bool confine_flow,
                              SearchResult& result) {
  // A tube stops kCoreRings short of a segment's depth, so every segment deeper than the vanishing depth keeps a
  // core the search and the flow cannot take: only small segments may vanish.
  const Depths depths = segment_depths(V, F, t, face_labels);
  const double vanishing = std::max(options.vanishing_depth * std::sqrt(area.mesh), kVanishingDepthRings * h);
  result.vanishing_depth = vanishing;
  // How far from its boundary a segment may be taken: all of a small one, all but a core of a deeper one.
  auto outside_core = [&](int label) {
    const auto it = depths.depth.find(label);
    const double d = it == depths.depth.end() ? 0.0 : it->second;
    return d > vanishing ? d - kCoreRings * h : INFINITY;
  };
  auto reach_into = [&](int label, double width) { return std::min(width, outside_core(label)); };

  result.free_vertices.assign(t.num_vertices, 0);
  result.fidelity_rate.setZero(t.num_vertices);
  Vector distance = Vector::Constant(t.num_vertices, INFINITY);
  std::vector<int> reached;
  std::vector<Tube> tubes;
  std::map<int, double> segment_lambda;  // the largest lambda of a segment's tubes
  for (const auto& [pair, pair_seeds] : interface_vertices(t, face_labels)) {
    Tube tube;
    tube.a = pair.first;
    tube.b = pair.second;
    const double width = std::max(options.width * std::sqrt(std::min(area.label.at(tube.a), area.label.at(tube.b))),
                                  kMinimumTubeRings * h);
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
    for (int l : {tube.a, tube.b}) segment_lambda[l] = std::max(segment_lambda[l], tube.lambda);
    std::sort(tube.faces.begin(), tube.faces.end());
    tube.faces.erase(std::unique(tube.faces.begin(), tube.faces.end()), tube.faces.end());
    tubes.push_back(std::move(tube));
  }
  if (!confine_flow)
    for (int v = 0; v < t.num_vertices; ++v) {
      const auto it = segment_lambda.find(depths.vertex_label(v));
      if (it != segment_lambda.end() && depths.distance(v) < outside_core(it->first)) {
        result.free_vertices[v] = 1;
        result.fidelity_rate(v) = std::max(result.fidelity_rate(v), it->second);
      }
    }
  return tubes;
}

// Swap moves: two labels that meet in the tubes exchange faces by a minimum cut, until no face changes; every move
// lowers J. A move of labels a, b spans every tube its a-b boundary lies in, whatever the labels the input had
// there, as the flow may move any tube vertex to any phase: a segment taken into one neighbour can then be taken
// into another, and two labels that meet only after a move (a segment between them pinched off) get a move of
// their own. Moves restricted to their own input boundary's tube leave the flow to finish such changes, by the
// slow slide of their junctions (steps that grow with the resolution).
class SwapMoves {
 public:
  SwapMoves(const Vertices& V, const Faces& F, const MeshTopology& t, const IntVector& input, const Vector& face_area,
            const Vector& g, double h, const std::vector<Tube>& tubes)
      : V_(V),
        F_(F),
        t_(t),
        input_(input),
        face_area_(face_area),
        g_(g),
        h_(h),
        tubes_(tubes),
        lambda_(Vector::Zero(t.num_faces)),
        node_(t.num_faces, -1),
        changed_by_(t.num_faces, -1),
        changed_at_(t.num_faces, -1),
        in_region_(t.num_faces, 0),
        view_at_(t.num_faces, -1),
        view_size_(t.num_faces, 0) {
    size_t faces = 0;  // a face has 12 links where 6 faces meet at each corner; the faces next to tubes add a few
    for (const Tube& tube : tubes) {
      faces += tube.faces.size();
      for (int f : tube.faces) lambda_(f) = std::max(lambda_(f), tube.lambda);  // as the flow's fidelity rate
    }
    views_.reserve(13 * faces);
  }

  // Sweeps over the label pairs that meet in the tubes until none changes a face (at most kMaxSearchSweeps);
  // returns the sweeps made.
  int run(IntVector& labels) {
    int sweeps = 0;
    for (int sweep = 0; sweep < kMaxSearchSweeps; ++sweep) {
      ++sweeps;
      int changed = 0;
      for (const auto& [pair, touching] : meeting_pairs(labels)) {
        Move& move = moves_[pair];
        std::vector<int> faces = region(pair, touching, labels);
        if (move.solved_at >= 0 && faces == move.faces && !touched_by_others(move)) continue;
        move.faces = std::move(faces);
        changed += solve(move, pair, labels);
      }
      if (changed == 0) break;
    }
    return sweeps;
  }

 private:
  struct Move {
    std::vector<int> faces;  // the faces of its last cut, sorted
    long solved_at = -1;
    int id = -1;
  };

  // The label pairs that meet across an edge of a tube face, each with the tubes its boundary lies in.
  std::map<std::pair<int, int>, std::set<int>> meeting_pairs(const IntVector& labels) const {
    std::map<std::pair<int, int>, std::set<int>> pairs;
    for (size_t k = 0; k < tubes_.size(); ++k)
      for (int f : tubes_[k].faces)
        for (int c = 0; c < 3; ++c) {
          const int e = t_.face_edges(f, c);
          const int q = t_.edge_faces(e, 0) == f ? t_.edge_faces(e, 1) : t_.edge_faces(e, 0);
          if (q < 0 || labels(q) < 0 || labels(f) < 0 || labels(q) == labels(f)) continue;
          pairs[{std::min(labels(f), labels(q)), std::max(labels(f), labels(q))}].insert(static_cast<int>(k));
        }
    return pairs;
  }

  // The faces of the touching tubes now labelled a or b.
  std::vector<int> region(const std::pair<int, int>& pair, const std::set<int>& touching, const IntVector& labels) {
    std::vector<int> faces;
    for (int k : touching)
      for (int f : tubes_[k].faces)
        if ((labels(f) == pair.first || labels(f) == pair.second) && !in_region_[f]) {
          in_region_[f] = 1;
          faces.push_back(f);
        }
    for (int f : faces) in_region_[f] = 0;
    std::sort(faces.begin(), faces.end());
    return faces;
  }

  // A move's cut depends only on its faces and the labels in and next to them, so a later sweep solves it again
  // only if its faces differ or another move changed a face there since (its own changes leave its problem as it
  // was).
  bool changed_by_other(int f, const Move& move) const {
    return f >= 0 && changed_at_[f] > move.solved_at && changed_by_[f] != move.id;
  }
  bool touched_by_others(const Move& move) const {
    for (int f : move.faces) {
      if (changed_by_other(f, move)) return true;
      for (int c = 0; c < 3; ++c) {
        const int e = t_.face_edges(f, c);
        if (changed_by_other(t_.edge_faces(e, 0), move) || changed_by_other(t_.edge_faces(e, 1), move)) return true;
      }
    }
    return false;
  }

  // g where a cut between faces f and q passes: the mean over the corners they share.
  double g_between(int f, int q) const {
    double sum = 0;
    int shared = 0;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        if (F_(f, i) == F_(q, j)) {
          sum += g_(F_(f, i));
          ++shared;
        }
    return sum / shared;
  }

  double g_face(int f) const { return (g_(F_(f, 0)) + g_(F_(f, 1)) + g_(F_(f, 2))) / 3; }

  // Face f's links as seen from f (at views_[view_at_[f]], view_size_[f] of them), computed once per search: tubes
  // overlap at junctions, and sweeps repeat. Returns where they start.
  long view(int f) {
    if (view_at_[f] < 0) {
      face_links(V_, F_, t_, f, h_, scratch_);
      view_at_[f] = static_cast<long>(views_.size());
      views_.insert(views_.end(), scratch_.begin(), scratch_.end());
      view_size_[f] = static_cast<int>(scratch_.size());
    }
    return view_at_[f];
  }

  // The share of f in q's view (ordered by face).
  double share_of(int q, int f) {
    const long at = view(q);  // before views_.data(): computing q's view may move views_
    const FaceLink* begin = views_.data() + at;
    const FaceLink* end = begin + view_size_[q];
    const FaceLink* it = std::lower_bound(begin, end, f, [](const FaceLink& l, int x) { return l.face < x; });
    return it != end && it->face == f ? it->weight : 0.0;
  }

  // The minimum cut of a move's faces still labelled a or b: Crofton links between faces sharing a vertex, the
  // faces next to them as terminals, and the fidelity to the input labels. Returns the faces that changed label.
  int solve(Move& move, const std::pair<int, int>& pair, IntVector& labels) {
    const auto [a, b] = pair;
    if (move.id < 0) move.id = next_id_++;
    const std::vector<int>& faces = move.faces;
    for (size_t i = 0; i < faces.size(); ++i) node_[faces[i]] = static_cast<int>(i);
    size_t ends = 0;  // each link inside the move is seen from both of its faces
    for (int f : faces) {
      view(f);
      ends += view_size_[f];
    }
    MinCut cut(static_cast<int>(faces.size()), ends / 2);
    for (size_t i = 0; i < faces.size(); ++i) {
      const int f = faces[i], n = static_cast<int>(i);
      const long mine = view(f);
      for (int j = 0; j < view_size_[f]; ++j) {
        const int q = views_[mine + j].face, other = node_[q];
        if (other >= 0 && q < f) continue;                            // added from q's side
        if (other < 0 && labels(q) != a && labels(q) != b) continue;  // paid whatever f's label
        const double their_share = share_of(q, f);                    // may grow views_: index it again below
        const double cost = 0.5 * h_ * (views_[mine + j].weight + their_share) * g_between(f, q);
        if (other >= 0) {
          cut.add_link(n, other, cost);
        } else if (labels(q) == a) {
          cut.add_source(n, cost);
        } else {
          cut.add_sink(n, cost);
        }
      }
      const double area_cost = lambda_(f) * face_area_(f) * fidelity_density(g_face(f));
      if (input_(f) == a) cut.add_source(n, area_cost);
      if (input_(f) == b) cut.add_sink(n, area_cost);
    }
    cut.solve();
    move.solved_at = ++clock_;
    int changed = 0;
    for (size_t i = 0; i < faces.size(); ++i) {
      const int f = faces[i];
      const int label = cut.on_source_side(static_cast<int>(i)) ? a : b;
      if (label != labels(f)) {
        ++changed;
        changed_by_[f] = move.id;
        changed_at_[f] = clock_;
      }
      labels(f) = label;
      node_[f] = -1;
    }
    return changed;
  }

  const Vertices& V_;
  const Faces& F_;
  const MeshTopology& t_;
  const IntVector& input_;
  const Vector& face_area_;
  const Vector& g_;
  const double h_;  // the unit of the links' weights
  const std::vector<Tube>& tubes_;
  Vector lambda_;  // #F the largest lambda of the tubes a face lies in
  std::map<std::pair<int, int>, Move> moves_;
  std::vector<int> node_, changed_by_;
  std::vector<long> changed_at_;
  std::vector<char> in_region_;
  std::vector<FaceLink> views_, scratch_;
  std::vector<long> view_at_;
  std::vector<int> view_size_;
  long clock_ = 0;
  int next_id_ = 0;
};

}  // namespace

bool too_coarse_for_segments(const Vertices& V, const Faces& F, const MeshTopology& t, const IntVector& face_labels,
                             const SearchOptions& options) {
  const Areas area = areas_of(V, F, t, face_labels);
  const double h = mean_edge_length(V, t), depth = options.vanishing_depth * std::sqrt(area.mesh);
  if (kVanishingDepthRings * h <= depth) return false;
  const Depths depths = segment_depths(V, F, t, face_labels);
  std::map<int, std::vector<Eigen::Index>> boundary;  // each label's edges to another label
  for (Eigen::Index e = 0; e < t.edges.rows(); ++e) {
    const int f0 = t.edge_faces(e, 0), f1 = t.edge_faces(e, 1);
    if (f1 < 0 || face_labels(f0) == face_labels(f1)) continue;
    boundary[face_labels(f0)].push_back(e);
    boundary[face_labels(f1)].push_back(e);
  }
  for (const auto& [label, edges] : boundary) {
    const auto it = depths.depth.find(label);
    if (label < 0 || (it != depths.depth.end() && it->second >= kCoreRings * h)) continue;
    // Too shallow for a core along its vertices: is it deeper than the vanishing depth between them, as a finer
    // mesh would measure it? The distance from its faces' centroids to its boundary says.
    for (int f = 0; f < t.num_faces; ++f) {
      if (face_labels(f) != label) continue;
      const Vec3 c = (V.row(F(f, 0)) + V.row(F(f, 1)) + V.row(F(f, 2))) / 3.0;
      double nearest = INFINITY;
      for (const Eigen::Index e : edges) {
        const Vec3 a = V.row(t.edges(e, 0)), b = V.row(t.edges(e, 1));
        const double s = std::clamp((c - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
        nearest = std::min(nearest, (c - a - s * (b - a)).norm());
      }
      if (nearest > depth) return true;
    }
  }
  return false;
}

SearchResult search_boundaries(const Vertices& V, const Faces& F, const MeshTopology& t, const IntVector& face_labels,
                               const Vector& g, const SearchOptions& options, bool confine_flow) {
  // The limits of width and fidelity are validate()'s (options_schema.h); refine() resolves an automatic fidelity.
  if (!options.fidelity) throw std::invalid_argument("search_boundaries needs a fidelity");
  SearchResult result;
  result.face_labels = face_labels;
  if (options.width == 0) return result;
  const Areas area = areas_of(V, F, t, face_labels);
  const double h = mean_edge_length(V, t);
  const std::vector<Tube> tubes = build_tubes(V, F, t, face_labels, area, h, options, confine_flow, result);
  result.tubes = static_cast<int>(tubes.size());
  result.sweeps = SwapMoves(V, F, t, face_labels, area.face, g, h, tubes).run(result.face_labels);
  return result;
}

}  // namespace segrefine
