#include "segrefine/concavity.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace segrefine {
namespace {

// True when face f traverses edge a->b in this direction.
bool traverses(const Faces& F, int f, int a, int b) {
  for (int k = 0; k < 3; ++k)
    if (F(f, k) == a && F(f, (k + 1) % 3) == b) return true;
  return false;
}

}  // namespace

std::vector<int> outward_face_orientation(const Vertices& V, const Faces& F, const MeshTopology& t) {
  std::vector<int> sign(t.num_faces, 0);
  std::vector<int> queue;
  for (int start = 0; start < t.num_faces; ++start) {
    if (sign[start] != 0) continue;
    sign[start] = 1;
    queue.assign(1, start);
    bool closed = true;
    for (size_t head = 0; head < queue.size(); ++head) {
      const int f = queue[head];
      for (int k = 0; k < 3; ++k) {
        const int e = t.face_edges(f, k);
        const int g = t.edge_faces(e, 0) == f ? t.edge_faces(e, 1) : t.edge_faces(e, 0);
        if (g < 0) {
          closed = false;
          continue;
        }
        const int a = F(f, k), b = F(f, (k + 1) % 3);
        // Consistent neighbours traverse the shared edge in opposite directions.
        const int wanted = sign[f] * (traverses(F, g, b, a) ? 1 : -1);
        if (sign[g] == 0) {
          sign[g] = wanted;
          queue.push_back(g);
        } else if (sign[g] != wanted) {
          std::ostringstream s;
          s << "the mesh is non-orientable around edge (" << std::min(a, b) << ", " << std::max(a, b)
            << "): concavity needs an inside and an outside; use the colour or constriction criterion";
          throw std::invalid_argument(s.str());
        }
      }
    }
    if (!closed) continue;  // open components keep their (now consistent) winding
    double volume = 0;
    for (int f : queue) {
      const Vec3 a = V.row(F(f, 0)), b = V.row(F(f, 1)), c = V.row(F(f, 2));
      volume += sign[f] * a.dot(b.cross(c)) / 6;
    }
    if (volume < 0)
      for (int f : queue) sign[f] = -sign[f];
  }
  return sign;
}

Vector min_curvature(const Vertices& V, const Faces& F, const DifferentialOperators& ops, int smoothing_iterations) {
  const auto& t = ops.topology;
  const std::vector<int> face_sign = outward_face_orientation(V, F, t);
  Vector k(t.num_vertices);
  for (int v = 0; v < t.num_vertices; ++v) {
    // vertex_normals orients a vertex's normal by the winding of its first incident face.
    const bool outward = face_sign[t.vertex_faces[v][0]] > 0;
    k(v) = outward ? ops.fits[v].k_min : -ops.fits[v].k_max;
  }
  Vector next(t.num_vertices);
  for (int it = 0; it < smoothing_iterations; ++it) {
    for (int v = 0; v < t.num_vertices; ++v) {
      double sum = k(v);
      for (int w : t.vertex_neighbors[v]) sum += k(w);
      next(v) = sum / (1 + t.vertex_neighbors[v].size());
    }
    k.swap(next);
  }
  return k;
}

Vector concavity_indicator(const Vertices& V, const Faces& F, const DifferentialOperators& ops,
                           const ConcavityOptions& options, double* gamma_used) {
  if (!(options.gamma >= 0) || !std::isfinite(options.gamma))
    throw std::invalid_argument("gamma must be a finite non-negative number (0 = automatic)");
  if (!(options.exponent > 0)) throw std::invalid_argument("the exponent n of Eq. 5 must be positive");
  const Vector K = min_curvature(V, F, ops, options.smoothing_iterations).cwiseMin(0.0);
  double gamma = options.gamma;
  if (gamma == 0) {
    // Average radius as the Princeton benchmark defines it: area-weighted distance of faces to the centroid.
    double area = 0, radius = 0;
    Vec3 centre = Vec3::Zero();
    std::vector<double> face_area(F.rows());
    Vector vertex_area = Vector::Zero(K.size());
    for (Eigen::Index f = 0; f < F.rows(); ++f) {
      const Vec3 a = V.row(F(f, 0)), b = V.row(F(f, 1)), c = V.row(F(f, 2));
      face_area[f] = 0.5 * (b - a).cross(c - a).norm();
      area += face_area[f];
      centre += face_area[f] * (a + b + c) / 3;
      for (int k = 0; k < 3; ++k) vertex_area(F(f, k)) += face_area[f] / 3;
    }
    centre /= area;
    for (Eigen::Index f = 0; f < F.rows(); ++f) {
      const Vec3 a = V.row(F(f, 0)), b = V.row(F(f, 1)), c = V.row(F(f, 2));
      radius += face_area[f] * ((a + b + c) / 3 - centre).norm();
    }
    radius /= area;
    // The median of |K| weighted by the concavity itself (|K| dA): half of the mesh's concavity lies at a smaller
    // |K|. Vertices of flat or cylindrical parts, concave only by rounding or by the noise of coordinates stored in
    // single precision, weigh nothing; counted by number, as a quantile of vertices counts them, they pull gamma to
    // the floor wherever such parts outnumber a crease's vertices, and g saturates across the crease
    // (docs/design.md).
    std::vector<std::pair<double, double>> concave;  // (|K|, |K| dA)
    double total = 0;
    for (Eigen::Index v = 0; v < K.size(); ++v)
      if (K(v) < 0) {
        concave.emplace_back(-K(v), -K(v) * vertex_area(v));
        total += concave.back().second;
      }
    std::sort(concave.begin(), concave.end());
    double median = 0, below = 0;
    for (const auto& [k, weight] : concave) {
      below += weight;
      median = k;
      if (below >= 0.5 * total) break;
    }
    gamma = std::max(median, 1.0 / radius);
  }
  if (gamma_used) *gamma_used = gamma;
  Vector g(K.size());
  for (Eigen::Index v = 0; v < K.size(); ++v) g(v) = 1.0 / (1.0 + std::pow(-K(v) / gamma, options.exponent));
  return g;
}

}  // namespace segrefine
