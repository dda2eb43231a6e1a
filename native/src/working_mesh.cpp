#include "segrefine/working_mesh.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <tuple>
#include <unordered_map>

namespace segrefine {
namespace {

double surface_area(const Vertices& V, const Faces& F) {
  double area = 0;
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const Vec3 p0 = V.row(F(f, 0)), p1 = V.row(F(f, 1)), p2 = V.row(F(f, 2));
    area += 0.5 * (p1 - p0).cross(p2 - p0).norm();
  }
  return area;
}

uint64_t edge_key(int a, int b) {
  if (a > b) std::swap(a, b);
  return (static_cast<uint64_t>(a) << 32) | static_cast<uint32_t>(b);
}

// A corner of a face being made: its vertex and its coordinates in the parent face.
struct Corner {
  int vertex;
  Eigen::RowVector3d barycentric;
};

// The faces of one pass, as they are made.
struct Faces3 {
  std::vector<std::array<int, 3>> corners;
  std::vector<int> parent;
  std::vector<Eigen::Matrix3d> barycentric;
  void add(int parent_face, const Corner& a, const Corner& b, const Corner& c) {
    corners.push_back({a.vertex, b.vertex, c.vertex});
    parent.push_back(parent_face);
    Eigen::Matrix3d B;
    B << a.barycentric, b.barycentric, c.barycentric;
    barycentric.push_back(B);
  }
};

// One face split at the midpoints of its long edges (mid[k] on edge k -> k + 1, -1 where it is short), keeping
// its winding.
void split_face(const std::vector<Vec3>& P, const Corner (&c)[3], const Corner (&m)[3], const int (&mid)[3], int parent,
                Faces3& out) {
  const int count = (mid[0] >= 0) + (mid[1] >= 0) + (mid[2] >= 0);
  if (count == 0) {
    out.add(parent, c[0], c[1], c[2]);
  } else if (count == 3) {
    out.add(parent, c[0], m[0], m[2]);
    out.add(parent, m[0], c[1], m[1]);
    out.add(parent, m[2], m[1], c[2]);
    out.add(parent, m[0], m[1], m[2]);
  } else if (count == 1) {
    const int r = mid[0] >= 0 ? 0 : (mid[1] >= 0 ? 1 : 2);
    out.add(parent, c[r], m[r], c[(r + 2) % 3]);
    out.add(parent, m[r], c[(r + 1) % 3], c[(r + 2) % 3]);
  } else {
    // Edges a -> b and b -> c split, c -> a not: the corner at b is cut off, and the quad left is split along its
    // shorter diagonal.
    const int r = mid[2] < 0 ? 0 : (mid[0] < 0 ? 1 : 2);
    const Corner &a = c[r], &b = c[(r + 1) % 3], &cc = c[(r + 2) % 3], &ab = m[r], &bc = m[(r + 1) % 3];
    out.add(parent, ab, b, bc);
    if ((P[a.vertex] - P[bc.vertex]).squaredNorm() <= (P[ab.vertex] - P[cc.vertex]).squaredNorm()) {
      out.add(parent, a, ab, bc);
      out.add(parent, a, bc, cc);
    } else {
      out.add(parent, a, ab, cc);
      out.add(parent, ab, bc, cc);
    }
  }
}

}  // namespace

std::optional<WorkingMesh> split_long_edges(const Vertices& V, const Faces& F, double max_edge) {
  const double longest = max_edge * max_edge;
  const double limit = 8.0 * static_cast<double>(F.rows()) + 64.0 * surface_area(V, F) / longest;
  std::vector<Vec3> points(V.rows());
  for (Eigen::Index v = 0; v < V.rows(); ++v) points[v] = V.row(v);
  Faces3 faces;
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    faces.add(static_cast<int>(f), {F(f, 0), {1, 0, 0}}, {F(f, 1), {0, 1, 0}}, {F(f, 2), {0, 0, 1}});
  for (;;) {
    std::unordered_map<uint64_t, int> midpoint;
    for (const auto& c : faces.corners)
      for (int k = 0; k < 3; ++k) {
        const int a = c[k], b = c[(k + 1) % 3];
        if ((points[a] - points[b]).squaredNorm() <= longest) continue;
        if (midpoint.emplace(edge_key(a, b), static_cast<int>(points.size())).second)
          points.push_back(0.5 * (points[a] + points[b]));
      }
    if (midpoint.empty()) break;
    Faces3 next;
    for (size_t f = 0; f < faces.corners.size(); ++f) {
      const auto& v = faces.corners[f];
      const Eigen::Matrix3d& B = faces.barycentric[f];
      Corner c[3], m[3];
      int mid[3];
      for (int k = 0; k < 3; ++k) c[k] = {v[k], B.row(k)};
      for (int k = 0; k < 3; ++k) {
        const auto it = midpoint.find(edge_key(v[k], v[(k + 1) % 3]));
        mid[k] = it == midpoint.end() ? -1 : it->second;
        m[k] = {mid[k], 0.5 * (B.row(k) + B.row((k + 1) % 3))};
      }
      split_face(points, c, m, mid, faces.parent[f], next);
    }
    if (static_cast<double>(next.corners.size()) > limit) return std::nullopt;
    faces = std::move(next);
  }
  WorkingMesh w;
  w.V.resize(static_cast<Eigen::Index>(points.size()), 3);
  for (size_t v = 0; v < points.size(); ++v) w.V.row(static_cast<Eigen::Index>(v)) = points[v];
  w.F.resize(static_cast<Eigen::Index>(faces.corners.size()), 3);
  w.parent.resize(w.F.rows());
  for (size_t f = 0; f < faces.corners.size(); ++f) {
    for (int k = 0; k < 3; ++k) w.F(static_cast<Eigen::Index>(f), k) = faces.corners[f][k];
    w.parent(static_cast<Eigen::Index>(f)) = faces.parent[f];
  }
  w.corner_barycentric = std::move(faces.barycentric);
  return w;
}

Eigen::MatrixXd working_vertex_values(const WorkingMesh& w, const Faces& F, const Eigen::MatrixXd& values) {
  Eigen::MatrixXd out(w.V.rows(), values.cols());
  std::vector<char> done(w.V.rows(), 0);
  for (Eigen::Index f = 0; f < w.F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int v = w.F(f, k);
      if (done[v]) continue;
      done[v] = 1;
      const int p = w.parent(f);
      out.row(v).setZero();
      for (int j = 0; j < 3; ++j) out.row(v) += w.corner_barycentric[f](k, j) * values.row(F(p, j));
    }
  return out;
}

Eigen::MatrixXd working_corner_values(const WorkingMesh& w, const Eigen::MatrixXd& values) {
  Eigen::MatrixXd out(3 * w.F.rows(), values.cols());
  for (Eigen::Index f = 0; f < w.F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      out.row(3 * f + k).setZero();
      for (int j = 0; j < 3; ++j) out.row(3 * f + k) += w.corner_barycentric[f](k, j) * values.row(3 * w.parent(f) + j);
    }
  return out;
}

IntVector working_face_labels(const WorkingMesh& w, const IntVector& labels) {
  IntVector out(w.F.rows());
  for (Eigen::Index f = 0; f < w.F.rows(); ++f) out(f) = labels(w.parent(f));
  return out;
}

IntVector input_face_labels(const WorkingMesh& w, int num_input_faces, const IntVector& labels) {
  std::vector<std::tuple<int, int, double>> shares;  // (parent, label, area)
  shares.reserve(w.F.rows());
  for (Eigen::Index f = 0; f < w.F.rows(); ++f) {
    const Vec3 p0 = w.V.row(w.F(f, 0)), p1 = w.V.row(w.F(f, 1)), p2 = w.V.row(w.F(f, 2));
    shares.emplace_back(w.parent(f), labels(f), 0.5 * (p1 - p0).cross(p2 - p0).norm());
  }
  std::sort(shares.begin(), shares.end());
  IntVector out = IntVector::Constant(num_input_faces, -1);
  std::vector<double> best(num_input_faces, -1);
  for (size_t i = 0; i < shares.size();) {
    const int parent = std::get<0>(shares[i]), label = std::get<1>(shares[i]);
    double sum = 0;
    for (; i < shares.size() && std::get<0>(shares[i]) == parent && std::get<1>(shares[i]) == label; ++i)
      sum += std::get<2>(shares[i]);
    if (sum > best[parent]) best[parent] = sum, out(parent) = label;
  }
  return out;
}

ZeroLevelSet input_curves(const WorkingMesh& w, const MeshTopology& input, const Faces& F, const ZeroLevelSet& curves) {
  auto on_input = [&](const CurvePoint& p) {
    CurvePoint q;
    q.xyz = p.xyz;
    const int parent = w.parent(p.face);
    const Eigen::RowVector3d b = p.barycentric.transpose() * w.corner_barycentric[p.face];
    int j = 0;
    for (int k = 1; k < 3; ++k)
      if (std::abs(b(k)) < std::abs(b(j))) j = k;
    // A split point of an input edge has exactly 0 for the corner opposite it; a point inside a face has none.
    if (p.edge < 0 || std::abs(b(j)) > 1e-12) {
      q.face = parent;
      q.barycentric = b.transpose();
      return q;
    }
    const int e = input.face_edges(parent, (j + 1) % 3);
    const int from = F(parent, (j + 1) % 3);
    const double along = b((j + 2) % 3) / (b((j + 1) % 3) + b((j + 2) % 3));
    q.edge = e;
    q.edge_t = input.edges(e, 0) == from ? along : 1 - along;
    q.face = input.edge_faces(e, 0);
    for (int k = 0; k < 3; ++k) {
      const int v = F(q.face, k);
      q.barycentric(k) = v == input.edges(e, 0) ? 1 - q.edge_t : (v == input.edges(e, 1) ? q.edge_t : 0.0);
    }
    return q;
  };
  ZeroLevelSet out;
  out.curves.reserve(curves.curves.size());
  for (const Curve& c : curves.curves) {
    Curve d;
    d.closed = c.closed;
    d.label_a = c.label_a;
    d.label_b = c.label_b;
    d.points.reserve(c.points.size());
    for (const CurvePoint& p : c.points) d.points.push_back(on_input(p));
    out.curves.push_back(std::move(d));
  }
  for (const CurvePoint& p : curves.junctions) {
    CurvePoint q = p;
    q.face = w.parent(p.face);
    q.barycentric = (p.barycentric.transpose() * w.corner_barycentric[p.face]).transpose();
    out.junctions.push_back(q);
  }
  return out;
}

}  // namespace segrefine
