#include "segrefine/labels.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <map>

namespace segrefine {
namespace {

using Point2 = Eigen::Vector2d;

double polygon_area(const std::vector<Point2>& p) {
  double a = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    const Point2& q = p[i];
    const Point2& r = p[(i + 1) % p.size()];
    a += q.x() * r.y() - q.y() * r.x();
  }
  return 0.5 * std::abs(a);
}

// Keeps the part of polygon p where the affine function with corner values (d0, d1, d2) at the reference triangle
// (0,0), (1,0), (0,1) is <= 0 (Sutherland-Hodgman against one half-plane).
std::vector<Point2> clip(const std::vector<Point2>& p, const std::array<double, 3>& d) {
  auto value = [&](const Point2& q) { return d[0] + (d[1] - d[0]) * q.x() + (d[2] - d[0]) * q.y(); };
  std::vector<Point2> out;
  for (size_t i = 0; i < p.size(); ++i) {
    const Point2& a = p[i];
    const Point2& b = p[(i + 1) % p.size()];
    const double va = value(a), vb = value(b);
    if (va <= 0) out.push_back(a);
    if ((va < 0 && vb > 0) || (va > 0 && vb < 0)) out.push_back(a + (va / (va - vb)) * (b - a));
  }
  return out;
}

}  // namespace

IntVector vertex_labels_from_faces(const Vertices& V, const Faces& F, const MeshTopology& t,
                                   const IntVector& face_labels) {
  IntVector labels(t.num_vertices);
  std::map<int, double> area_of;
  for (int v = 0; v < t.num_vertices; ++v) {
    area_of.clear();
    for (int f : t.vertex_faces[v]) {
      const Vec3 a = V.row(F(f, 0)), b = V.row(F(f, 1)), c = V.row(F(f, 2));
      area_of[face_labels(f)] += (b - a).cross(c - a).norm();
    }
    int best = area_of.begin()->first;
    for (const auto& [label, area] : area_of)
      if (area > area_of[best]) best = label;  // strict: ties keep the smaller label (map order)
    labels(v) = best;
  }
  return labels;
}

IntVector face_labels_from_phases(const Faces& F, const IntVector& vertex_labels,
                                  const std::function<double(int, int)>& phi) {
  IntVector labels(F.rows());
  const std::vector<Point2> triangle = {Point2(0, 0), Point2(1, 0), Point2(0, 1)};
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    std::array<int, 3> phases = {vertex_labels(F(f, 0)), vertex_labels(F(f, 1)), vertex_labels(F(f, 2))};
    if (phases[0] == phases[1] && phases[1] == phases[2]) {
      labels(f) = phases[0];
      continue;
    }
    std::sort(phases.begin(), phases.end());
    const int count = static_cast<int>(std::unique(phases.begin(), phases.end()) - phases.begin());
    int best = phases[0];
    double best_area = -1;
    for (int i = 0; i < count; ++i) {
      std::vector<Point2> region = triangle;
      for (int j = 0; j < count && !region.empty(); ++j) {
        if (j == i) continue;
        std::array<double, 3> d;
        for (int k = 0; k < 3; ++k) d[k] = phi(F(f, k), phases[i]) - phi(F(f, k), phases[j]);
        region = clip(region, d);
      }
      const double area = region.size() >= 3 ? polygon_area(region) : 0.0;
      if (area > best_area) {
        best_area = area;
        best = phases[i];
      }
    }
    labels(f) = best;
  }
  return labels;
}

IntVector label_components(const MeshTopology& t, const IntVector& vertex_labels, std::vector<int>& count) {
  IntVector component = IntVector::Constant(t.num_vertices, -1);
  const int max_label = vertex_labels.size() ? std::max(vertex_labels.maxCoeff(), 0) : 0;
  count.assign(max_label + 1, 0);
  std::vector<int> stack;
  int next = 0;
  for (int s = 0; s < t.num_vertices; ++s) {
    if (component(s) >= 0) continue;
    const int label = vertex_labels(s);
    if (label >= 0) ++count[label];
    component(s) = next;
    stack.assign(1, s);
    while (!stack.empty()) {
      const int v = stack.back();
      stack.pop_back();
      for (int w : t.vertex_neighbors[v])
        if (component(w) < 0 && vertex_labels(w) == label) {
          component(w) = next;
          stack.push_back(w);
        }
    }
    ++next;
  }
  return component;
}

}  // namespace segrefine
