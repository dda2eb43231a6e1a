#include "segrefine/face_links.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace segrefine {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kMaxGap = kPi / 2;

Vec3 centroid(const Vertices& V, const Faces& F, int f) {
  return (V.row(F(f, 0)) + V.row(F(f, 1)) + V.row(F(f, 2))) / 3.0;
}

}  // namespace

void face_links(const Vertices& V, const Faces& F, const MeshTopology& t, int f, double h,
                std::vector<FaceLink>& links) {
  links.clear();
  auto across = [&](int face, int k) {  // the face across edge k of `face`, or -1
    const int e = t.face_edges(face, k);
    return t.edge_faces(e, 0) == face ? t.edge_faces(e, 1) : t.edge_faces(e, 0);
  };
  for (int k = 0; k < 3; ++k) {
    const int v = F(f, k);
    if (t.vertex_faces[v].size() <= kMaxFanLinks) {
      for (int q : t.vertex_faces[v])
        if (q != f) links.push_back({q, 0.0});
      continue;
    }
    // A fan wider than that: the faces within two steps across edges that hold v, so that a fan of n faces has
    // O(n) links, not n^2.
    for (int i = 0; i < 3; ++i) {
      const int n = across(f, i);
      if (n < 0 || (F(n, 0) != v && F(n, 1) != v && F(n, 2) != v)) continue;
      links.push_back({n, 0.0});
      for (int j = 0; j < 3; ++j) {
        const int q = across(n, j);
        if (q >= 0 && q != f && (F(q, 0) == v || F(q, 1) == v || F(q, 2) == v)) links.push_back({q, 0.0});
      }
    }
  }
  std::sort(links.begin(), links.end(), [](const FaceLink& x, const FaceLink& y) { return x.face < y.face; });
  links.erase(
      std::unique(links.begin(), links.end(), [](const FaceLink& x, const FaceLink& y) { return x.face == y.face; }),
      links.end());
  const Vec3 p0 = V.row(F(f, 0)), p1 = V.row(F(f, 1)), p2 = V.row(F(f, 2));
  const Vec3 cross = (p1 - p0).cross(p2 - p0);
  const double area = 0.5 * cross.norm();
  if (!(area > 0) || links.empty()) return;
  // The tangent frame of f: directions to the neighbours' centroids are angles in its plane.
  const Vec3 n = cross.normalized(), t1 = (p1 - p0).normalized(), t2 = n.cross(t1);
  const Vec3 c = (p0 + p1 + p2) / 3.0;
  struct Direction {
    double angle, distance;
    size_t link;
  };
  thread_local std::vector<Direction> directions;  // one per thread: refinements may run in parallel
  directions.resize(links.size());
  for (size_t i = 0; i < links.size(); ++i) {
    const Vec3 d = centroid(V, F, links[i].face) - c;
    directions[i] = {std::atan2(d.dot(t2), d.dot(t1)), std::max(d.norm(), kMinLinkDistance * h), i};
  }
  std::sort(directions.begin(), directions.end(),
            [](const Direction& x, const Direction& y) { return x.angle < y.angle; });
  const size_t m = directions.size();
  auto gap = [&](size_t i) {  // from direction i to the next, counter-clockwise
    const double next = i + 1 < m ? directions[i + 1].angle : directions[0].angle + 2 * kPi;
    return std::min(next - directions[i].angle, kMaxGap);
  };
  for (size_t i = 0; i < m; ++i) {
    const double dphi = 0.5 * (gap(i) + gap(i == 0 ? m - 1 : i - 1));
    links[directions[i].link].weight = static_cast<float>(area * dphi / (2 * directions[i].distance * h));
  }
}

}  // namespace segrefine
