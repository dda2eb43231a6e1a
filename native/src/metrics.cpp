#include "segrefine/metrics.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <queue>
#include <stdexcept>
#include <string>
#include <vector>

namespace segrefine {
namespace {

// Labels renumbered 0..count-1 (sorted by value), so the contingency table can be dense.
struct CompactLabels {
  std::vector<int> ids;
  int count = 0;
};

CompactLabels compact(const IntVector& labels) {
  std::vector<int> values(labels.data(), labels.data() + labels.size());
  std::sort(values.begin(), values.end());
  values.erase(std::unique(values.begin(), values.end()), values.end());
  CompactLabels out;
  out.count = static_cast<int>(values.size());
  out.ids.resize(static_cast<std::size_t>(labels.size()));
  for (Eigen::Index f = 0; f < labels.size(); ++f)
    out.ids[f] = static_cast<int>(std::lower_bound(values.begin(), values.end(), labels(f)) - values.begin());
  return out;
}

// Vertex graph of the mesh edges in CSR form, with Euclidean edge lengths, plus the cut vertices of each labelling.
struct EdgeGraph {
  std::vector<int> offsets, neighbors;
  std::vector<double> lengths;
};

struct HalfEdge {
  int a, b, face;
  bool operator<(const HalfEdge& o) const { return a != o.a ? a < o.a : (b != o.b ? b < o.b : face < o.face); }
};

std::vector<HalfEdge> sorted_face_edges(const Faces& F) {
  std::vector<HalfEdge> half_edges;
  half_edges.reserve(static_cast<std::size_t>(3 * F.rows()));
  for (int f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int u = F(f, k), w = F(f, (k + 1) % 3);
      half_edges.push_back({std::min(u, w), std::max(u, w), f});
    }
  std::sort(half_edges.begin(), half_edges.end());
  return half_edges;
}

EdgeGraph build_graph(const Vertices& V, const std::vector<HalfEdge>& half_edges) {
  const int n = static_cast<int>(V.rows());
  std::vector<std::array<int, 2>> edges;
  for (std::size_t i = 0; i < half_edges.size(); ++i)
    if (i == 0 || half_edges[i].a != half_edges[i - 1].a || half_edges[i].b != half_edges[i - 1].b)
      edges.push_back({half_edges[i].a, half_edges[i].b});
  EdgeGraph g;
  g.offsets.assign(n + 1, 0);
  for (const auto& e : edges) ++g.offsets[e[0] + 1], ++g.offsets[e[1] + 1];
  for (int v = 0; v < n; ++v) g.offsets[v + 1] += g.offsets[v];
  g.neighbors.resize(g.offsets[n]);
  g.lengths.resize(g.offsets[n]);
  std::vector<int> fill(g.offsets.begin(), g.offsets.end() - 1);
  for (const auto& e : edges) {
    const double length = (V.row(e[0]) - V.row(e[1])).norm();
    g.neighbors[fill[e[0]]] = e[1], g.lengths[fill[e[0]]++] = length;
    g.neighbors[fill[e[1]]] = e[0], g.lengths[fill[e[1]]++] = length;
  }
  return g;
}

// Vertices of edges whose incident faces do not all share one label.
std::vector<char> cut_vertices(int n, const std::vector<HalfEdge>& half_edges, const std::vector<int>& label_of) {
  std::vector<char> cut(n, 0);
  for (std::size_t begin = 0; begin < half_edges.size();) {
    std::size_t end = begin + 1;
    bool differs = false;
    while (end < half_edges.size() && half_edges[end].a == half_edges[begin].a &&
           half_edges[end].b == half_edges[begin].b) {
      differs |= label_of[half_edges[end].face] != label_of[half_edges[begin].face];
      ++end;
    }
    if (differs) cut[half_edges[begin].a] = cut[half_edges[begin].b] = 1;
    begin = end;
  }
  return cut;
}

// Multi-source Dijkstra along mesh edges: distance of every vertex to the nearest source.
std::vector<double> distance_to(const EdgeGraph& g, const std::vector<char>& sources) {
  const int n = static_cast<int>(sources.size());
  std::vector<double> dist(n, std::numeric_limits<double>::infinity());
  using Entry = std::pair<double, int>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> queue;
  for (int v = 0; v < n; ++v)
    if (sources[v]) dist[v] = 0, queue.push({0.0, v});
  while (!queue.empty()) {
    const auto [d, v] = queue.top();
    queue.pop();
    if (d > dist[v]) continue;
    for (int k = g.offsets[v]; k < g.offsets[v + 1]; ++k) {
      const double candidate = d + g.lengths[k];
      if (candidate < dist[g.neighbors[k]]) dist[g.neighbors[k]] = candidate, queue.push({candidate, g.neighbors[k]});
    }
  }
  return dist;
}

void validate(const Vertices& V, const Faces& F, const IntVector& labels_a, const IntVector& labels_b) {
  if (F.rows() == 0) throw std::invalid_argument("mesh has no faces");
  if (labels_a.size() != F.rows() || labels_b.size() != F.rows())
    throw std::invalid_argument("labels have " + std::to_string(labels_a.size()) + " and " +
                                std::to_string(labels_b.size()) + " entries, the mesh has " + std::to_string(F.rows()) +
                                " faces");
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k)
      if (F(f, k) < 0 || F(f, k) >= V.rows())
        throw std::invalid_argument("face " + std::to_string(f) + " refers to vertex " + std::to_string(F(f, k)) +
                                    " (the mesh has " + std::to_string(V.rows()) + ")");
  for (const IntVector* labels : {&labels_a, &labels_b})
    for (Eigen::Index f = 0; f < labels->size(); ++f)
      if ((*labels)(f) < -1)
        throw std::invalid_argument("face " + std::to_string(f) + " has label " + std::to_string((*labels)(f)) +
                                    " (labels are -1 or non-negative)");
}

// The faces' areas, their total, and the area-weighted mean of the face centroids.
struct FaceAreas {
  std::vector<double> area;
  Vec3 weighted_centroid = Vec3::Zero();
  double total = 0;
};

// The areas of the faces; throws when they sum to zero.
FaceAreas face_areas(const Vertices& V, const Faces& F) {
  const int m = static_cast<int>(F.rows());
  FaceAreas out;
  out.area.resize(m);
  for (int f = 0; f < m; ++f) {
    const Vec3 p = V.row(F(f, 0)), q = V.row(F(f, 1)), r = V.row(F(f, 2));
    out.area[f] = 0.5 * (q - p).cross(r - p).norm();
    out.weighted_centroid += out.area[f] * (p + q + r) / 3.0;
    out.total += out.area[f];
  }
  if (!(out.total > 0)) throw std::invalid_argument("mesh has zero total area");
  out.weighted_centroid /= out.total;
  return out;
}

// Contingency tables: face counts n_ij and areas I_ij of faces in segment i of A and j of B (row-major, cell
// i * b_count + j), their row and column sums, and each segment's largest overlap with one of the other's.
struct Contingency {
  int a_count = 0, b_count = 0;
  std::vector<double> count, overlap;
  std::vector<double> count_a, area_a, count_b, area_b;
  std::vector<double> best_a_for_b, best_b_for_a;
};

// The tables of two compact labellings, faces weighted by their areas.
Contingency contingency(const CompactLabels& a, const CompactLabels& b, const std::vector<double>& area) {
  Contingency c;
  c.a_count = a.count, c.b_count = b.count;
  const std::size_t cells = std::size_t(a.count) * std::size_t(b.count);
  c.count.assign(cells, 0.0), c.overlap.assign(cells, 0.0);
  for (std::size_t f = 0; f < area.size(); ++f) {
    const std::size_t cell = std::size_t(a.ids[f]) * b.count + b.ids[f];
    c.count[cell] += 1, c.overlap[cell] += area[f];
  }
  c.count_a.assign(a.count, 0.0), c.area_a.assign(a.count, 0.0), c.count_b.assign(b.count, 0.0);
  c.area_b.assign(b.count, 0.0), c.best_a_for_b.assign(b.count, 0.0), c.best_b_for_a.assign(a.count, 0.0);
  for (int i = 0; i < a.count; ++i)
    for (int j = 0; j < b.count; ++j) {
      const std::size_t cell = std::size_t(i) * b.count + j;
      c.count_a[i] += c.count[cell], c.area_a[i] += c.overlap[cell];
      c.count_b[j] += c.count[cell], c.area_b[j] += c.overlap[cell];
      c.best_a_for_b[j] = std::max(c.best_a_for_b[j], c.overlap[cell]);
      c.best_b_for_a[i] = std::max(c.best_b_for_a[i], c.overlap[cell]);
    }
  return c;
}

// Hamming distance and its missing and false-alarm rates.
void hamming_scores(const Contingency& c, double total_area, SegmentationScores& s) {
  // (A - sum_j max_i I_ij) summed per segment, so that identical segmentations give exactly 0.
  double unmatched_b = 0, unmatched_a = 0;
  for (int j = 0; j < c.b_count; ++j) unmatched_b += c.area_b[j] - c.best_a_for_b[j];
  for (int i = 0; i < c.a_count; ++i) unmatched_a += c.area_a[i] - c.best_b_for_a[i];
  s.rm = unmatched_b / total_area;
  s.rf = unmatched_a / total_area;
  s.hd = 0.5 * (s.rm + s.rf);
}

// 1 - Rand Index from pair counts: D = unordered face pairs together in exactly one of A and B. The benchmark's
// program reports 1 - RI = 2 D / (m - 1)^2 (checked to 6 decimals on 2567 human pairs), not the textbook
// D / (m (m - 1) / 2): a relative difference of 1/m.
double rand_index_error(const Contingency& c, int m) {
  auto pairs = [](double k) { return 0.5 * k * (k - 1); };
  double together_a = 0, together_b = 0, together_both = 0;
  for (double k : c.count_a) together_a += pairs(k);
  for (double k : c.count_b) together_b += pairs(k);
  for (double k : c.count) together_both += pairs(k);
  const double disagreeing_pairs = together_a + together_b - 2 * together_both;
  return m > 1 ? 2 * disagreeing_pairs / (double(m - 1) * double(m - 1)) : 0.0;
}

// Global and local consistency errors, regions measured by face count and by area.
void consistency_errors(const Contingency& c, int m, SegmentationScores& s) {
  // A face in cell (i, j) has E(A,B) = |R_A \ R_B| / |R_A| = (|A_i| - |A_i & B_j|) / |A_i|.
  auto refinement_error = [](double whole, double part) { return whole > 0 ? (whole - part) / whole : 0.0; };
  double gce_ab_f = 0, gce_ba_f = 0, lce_f = 0, gce_ab_a = 0, gce_ba_a = 0, lce_a = 0;
  for (int i = 0; i < c.a_count; ++i)
    for (int j = 0; j < c.b_count; ++j) {
      const std::size_t cell = std::size_t(i) * c.b_count + j;
      const double n_ij = c.count[cell];
      if (n_ij == 0) continue;
      const double ef_ab = refinement_error(c.count_a[i], n_ij), ef_ba = refinement_error(c.count_b[j], n_ij);
      const double ea_ab = refinement_error(c.area_a[i], c.overlap[cell]),
                   ea_ba = refinement_error(c.area_b[j], c.overlap[cell]);
      gce_ab_f += n_ij * ef_ab, gce_ba_f += n_ij * ef_ba, lce_f += n_ij * std::min(ef_ab, ef_ba);
      gce_ab_a += n_ij * ea_ab, gce_ba_a += n_ij * ea_ba, lce_a += n_ij * std::min(ea_ab, ea_ba);
    }
  s.gce_f = std::min(gce_ab_f, gce_ba_f) / m, s.lce_f = lce_f / m;
  s.gce_a = std::min(gce_ab_a, gce_ba_a) / m, s.lce_a = lce_a / m;
}

// Cut Discrepancy (metrics.h): NaN with cd_defined false unless both have cuts, reachable, and the radius is > 0.
void cut_discrepancy(const Vertices& V, const Faces& F, const CompactLabels& a, const CompactLabels& b,
                     const FaceAreas& areas, SegmentationScores& s) {
  const int m = static_cast<int>(F.rows()), n = static_cast<int>(V.rows());
  const std::vector<HalfEdge> half_edges = sorted_face_edges(F);
  const std::vector<char> cut_a = cut_vertices(n, half_edges, a.ids), cut_b = cut_vertices(n, half_edges, b.ids);
  const long cut_count_a = std::count(cut_a.begin(), cut_a.end(), 1),
             cut_count_b = std::count(cut_b.begin(), cut_b.end(), 1);
  s.cd = std::numeric_limits<double>::quiet_NaN();
  s.cd_defined = false;
  if (cut_count_a == 0 || cut_count_b == 0) return;
  const EdgeGraph graph = build_graph(V, half_edges);
  const std::vector<double> to_b = distance_to(graph, cut_b), to_a = distance_to(graph, cut_a);
  double sum = 0;
  for (int v = 0; v < n; ++v) sum += (cut_a[v] ? to_b[v] : 0.0) + (cut_b[v] ? to_a[v] : 0.0);
  double radius = 0;
  for (int f = 0; f < m; ++f) {
    const Vec3 centroid = (V.row(F(f, 0)) + V.row(F(f, 1)) + V.row(F(f, 2))).transpose() / 3.0;
    radius += areas.area[f] * (centroid - areas.weighted_centroid).norm();
  }
  radius /= areas.total;
  if (std::isfinite(sum) && radius > 0) {
    s.cd = sum / double(cut_count_a + cut_count_b) / radius;
    s.cd_defined = true;
  }
}

}  // namespace

SegmentationScores evaluate_segmentation(const Vertices& V, const Faces& F, const IntVector& labels_a,
                                         const IntVector& labels_b) {
  validate(V, F, labels_a, labels_b);
  const int m = static_cast<int>(F.rows());
  const CompactLabels a = compact(labels_a), b = compact(labels_b);
  const FaceAreas areas = face_areas(V, F);
  const Contingency table = contingency(a, b, areas.area);
  SegmentationScores s{};
  hamming_scores(table, areas.total, s);
  s.ri = rand_index_error(table, m);
  consistency_errors(table, m, s);
  cut_discrepancy(V, F, a, b, areas, s);
  return s;
}

std::vector<std::pair<std::string, double>> named_scores(const SegmentationScores& s) {
  return {{"CD", s.cd}, {"GCEf", s.gce_f}, {"LCEf", s.lce_f}, {"GCEa", s.gce_a}, {"LCEa", s.lce_a},
          {"HD", s.hd}, {"Rm", s.rm},      {"Rf", s.rf},      {"RI", s.ri}};
}

}  // namespace segrefine
