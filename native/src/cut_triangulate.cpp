#include "segrefine/cut_triangulate.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace segrefine {
namespace {

using Point = Eigen::Vector2d;

// Twice the signed area of (a, b, c): positive when counter-clockwise.
double orient(const Point& a, const Point& b, const Point& c) {
  return (b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x());
}

// The regions of the planar graph (boundary ring + constraints): each a ring of point ids, counter-clockwise.
// Half-edge 2i and 2i + 1 are the two directions of edge i; the ring's edges come first, their reverse directions
// (odd ids below 2 * ring size) face outside the triangle and start no region.
std::vector<std::vector<int>> trace_regions(const SubdividedTriangle& triangle) {
  const auto& P = triangle.points;
  const auto& ring = triangle.boundary;
  std::vector<int> from, to;
  auto add = [&](int a, int b) {
    from.push_back(a), to.push_back(b);
    from.push_back(b), to.push_back(a);
  };
  for (size_t i = 0; i < ring.size(); ++i) add(ring[i], ring[(i + 1) % ring.size()]);
  for (const auto& c : triangle.constraints) add(c[0], c[1]);
  const int half_edges = static_cast<int>(from.size());
  const int outer_end = 2 * static_cast<int>(ring.size());

  // Each point's outgoing half-edges by angle (counter-clockwise).
  std::vector<std::vector<int>> outgoing(P.size());
  for (int h = 0; h < half_edges; ++h) outgoing[from[h]].push_back(h);
  std::vector<int> slot(half_edges);
  for (auto& list : outgoing) {
    std::vector<double> angle;
    for (int h : list) {
      const Point d = P[to[h]] - P[from[h]];
      angle.push_back(std::atan2(d.y(), d.x()));
    }
    std::vector<int> order(list.size());
    for (size_t k = 0; k < order.size(); ++k) order[k] = static_cast<int>(k);
    std::sort(order.begin(), order.end(), [&](int x, int y) { return angle[x] < angle[y]; });
    std::vector<int> sorted;
    for (int k : order) sorted.push_back(list[k]);
    list = sorted;
    for (size_t k = 0; k < list.size(); ++k) slot[list[k]] = static_cast<int>(k);
  }
  // The region on the left of h continues with the edge clockwise next to h's reverse at h's end.
  auto next = [&](int h) {
    const auto& list = outgoing[to[h]];
    const int k = slot[h ^ 1];
    return list[(k + static_cast<int>(list.size()) - 1) % list.size()];
  };

  std::vector<std::vector<int>> regions;
  std::vector<char> visited(half_edges, 0);
  for (int start = 0; start < half_edges; ++start) {
    if (visited[start] || (start < outer_end && start % 2 == 1)) continue;
    std::vector<int> region;
    int h = start;
    do {
      if (visited[h] || (h < outer_end && h % 2 == 1) || static_cast<int>(region.size()) > half_edges)
        throw std::runtime_error("the curve pieces do not bound simple regions");
      visited[h] = 1;
      region.push_back(from[h]);
      h = next(h);
    } while (h != start);
    regions.push_back(std::move(region));
  }
  return regions;
}

// Ear clipping of one region (see the header for the choice of ears).
void clip_ears(const SubdividedTriangle& triangle, std::vector<int> ring, double eps,
               std::vector<std::array<int, 3>>& out) {
  const auto& P = triangle.points;
  const auto& sides = triangle.sides;
  auto admissible = [&](int a, int v, int b) {
    return (sides[a] & sides[v] & sides[b]) == 0 && orient(P[a], P[v], P[b]) > eps;
  };
  while (ring.size() > 3) {
    const int n = static_cast<int>(ring.size());
    int best = -1;
    double best_quality = -1;
    for (int i = 0; i < n; ++i) {
      const int a = ring[(i + n - 1) % n], v = ring[i], b = ring[(i + 1) % n];
      if (!admissible(a, v, b)) continue;
      bool empty = true;
      for (int j = 0; j < n && empty; ++j) {
        const int p = ring[j];
        if (p == a || p == v || p == b) continue;
        empty =
            !(orient(P[a], P[v], P[p]) >= -eps && orient(P[v], P[b], P[p]) >= -eps && orient(P[b], P[a], P[p]) >= -eps);
      }
      if (!empty) continue;
      const double squares = (P[v] - P[a]).squaredNorm() + (P[b] - P[v]).squaredNorm() + (P[a] - P[b]).squaredNorm();
      const double quality = 2 * std::sqrt(3.0) * orient(P[a], P[v], P[b]) / squares;
      if (quality > best_quality) best_quality = quality, best = i;
    }
    if (best < 0) throw std::runtime_error("a region has no admissible ear");
    out.push_back({ring[(best + n - 1) % n], ring[best], ring[(best + 1) % n]});
    ring.erase(ring.begin() + best);
  }
  if (ring.size() < 3 || !admissible(ring[0], ring[1], ring[2])) throw std::runtime_error("a region is degenerate");
  out.push_back({ring[0], ring[1], ring[2]});
}

}  // namespace

std::vector<std::array<int, 3>> triangulate_subdivided_triangle(const SubdividedTriangle& triangle) {
  const auto& P = triangle.points;
  const int n = static_cast<int>(P.size());
  if (static_cast<int>(triangle.sides.size()) != n || triangle.boundary.size() < 3)
    throw std::invalid_argument("a subdivided triangle needs a side mask per point and a boundary ring");
  double extent = 0;
  for (const auto& p : P) extent = std::max(extent, (p - P[triangle.boundary[0]]).squaredNorm());
  const double eps = 1e-14 * extent;  // rounding of orient() on collinear points is about 1e-16 extent

  std::vector<int> degree(n, 0);
  std::vector<char> on_boundary(n, 0);
  for (int p : triangle.boundary) on_boundary[p] = 1;
  for (const auto& c : triangle.constraints) {
    if (c[0] < 0 || c[0] >= n || c[1] < 0 || c[1] >= n || c[0] == c[1])
      throw std::invalid_argument("a constraint's point ids are out of range");
    if (triangle.sides[c[0]] & triangle.sides[c[1]]) throw std::invalid_argument("a constraint runs along a side");
    ++degree[c[0]], ++degree[c[1]];
  }
  for (int p = 0; p < n; ++p)
    if (!on_boundary[p] && degree[p] < 2)
      throw std::invalid_argument(degree[p] == 0 ? "a point inside the face lies on no curve"
                                                 : "a curve ends inside the face without reaching another curve");

  // Constraints crossing, or passing through a point, away from a common end.
  const auto& C = triangle.constraints;
  for (size_t i = 0; i < C.size(); ++i) {
    const Point &a = P[C[i][0]], &b = P[C[i][1]];
    for (int p = 0; p < n; ++p) {
      if (p == C[i][0] || p == C[i][1]) continue;
      const double along = (P[p] - a).dot(b - a) / (b - a).squaredNorm();
      if (std::abs(orient(a, b, P[p])) <= eps && along > 0 && along < 1)
        throw std::invalid_argument("a curve passes through a curve point it does not join");
    }
    for (size_t j = i + 1; j < C.size(); ++j) {
      if (C[j][0] == C[i][0] || C[j][0] == C[i][1] || C[j][1] == C[i][0] || C[j][1] == C[i][1]) continue;
      const Point &c = P[C[j][0]], &d = P[C[j][1]];
      if (orient(a, b, c) * orient(a, b, d) < 0 && orient(c, d, a) * orient(c, d, b) < 0)
        throw std::invalid_argument("two curves cross inside the face away from a common point");
    }
  }

  // Every inner point is reached from the boundary along constraints (else a region would have a hole).
  std::vector<std::vector<int>> adjacent(n);
  for (const auto& c : C) adjacent[c[0]].push_back(c[1]), adjacent[c[1]].push_back(c[0]);
  std::vector<char> reached(on_boundary);
  std::vector<int> queue(triangle.boundary.begin(), triangle.boundary.end());
  while (!queue.empty()) {
    const int p = queue.back();
    queue.pop_back();
    for (int q : adjacent[p])
      if (!reached[q]) reached[q] = 1, queue.push_back(q);
  }
  for (int p = 0; p < n; ++p)
    if (degree[p] > 0 && !reached[p])
      throw std::invalid_argument("a curve lies inside the face without reaching its edges");

  std::vector<std::array<int, 3>> triangles;
  for (const auto& region : trace_regions(triangle)) clip_ears(triangle, region, eps, triangles);
  return triangles;
}

}  // namespace segrefine
