#include "segrefine/local_fit.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

namespace segrefine {
namespace {

Vec3 face_normal_area(const Vertices& V, const Faces& F, int f) {
  const Vec3 a = V.row(F(f, 0)), b = V.row(F(f, 1)), c = V.row(F(f, 2));
  return 0.5 * (b - a).cross(c - a);
}

// +1 if faces f and g (sharing edge a-b) are wound consistently, i.e. traverse a-b in opposite directions.
int relative_winding(const Faces& F, int f, int g, int a, int b) {
  auto forward = [&](int face) {
    for (int k = 0; k < 3; ++k)
      if (F(face, k) == a && F(face, (k + 1) % 3) == b) return true;
    return false;
  };
  return forward(f) != forward(g) ? 1 : -1;
}

// Basis (t1, t2) of the plane orthogonal to n, deterministic: t1 from the first neighbour's direction.
void tangent_basis(const Vec3& n, const Vec3& towards, Vec3& t1, Vec3& t2) {
  Vec3 d = towards - towards.dot(n) * n;
  if (d.norm() < 1e-12 * (towards.norm() + 1e-300)) d = n.unitOrthogonal();
  t1 = d.normalized();
  t2 = n.cross(t1);
}

struct Fit {
  bool ok = false;
  double condition = 0.0;
  Eigen::MatrixXd phi;  // coefficients (d by #support) = pseudo-inverse of the design matrix
};

// Least-squares fit operator of Eq. 7 (linear: D = 3) or Eq. 8 (quadratic: D = 6), rows in the paper's order.
// u, v are scaled by the support radius before solving, which makes the condition number scale-free.
// A = Q R (Householder): the condition number of A is that of the D x D factor R (from the eigenvalues of R^T R, a
// fixed-size solve), and pinv(A) = R^-1 Q^T. Several times faster than an SVD of A, the bulk of the build time.
template <int D>
Fit fit_operator(const Eigen::VectorXd& u, const Eigen::VectorXd& v, double max_condition) {
  const int n = static_cast<int>(u.size());
  Fit fit;
  if (n < D) return fit;
  const double radius = std::max(std::sqrt((u.array().square() + v.array().square()).maxCoeff()), 1e-300);
  const Eigen::ArrayXd su = u.array() / radius, sv = v.array() / radius;
  Eigen::Matrix<double, Eigen::Dynamic, D> A(n, D);
  Eigen::Matrix<double, D, 1> column_scale;
  if constexpr (D == 6) {
    A << su * su, su * sv, sv * sv, su, sv, Eigen::VectorXd::Ones(n);
    column_scale << 1 / (radius * radius), 1 / (radius * radius), 1 / (radius * radius), 1 / radius, 1 / radius, 1;
  } else {
    A << su, sv, Eigen::VectorXd::Ones(n);
    column_scale << 1 / radius, 1 / radius, 1;
  }
  const Eigen::HouseholderQR<Eigen::Matrix<double, Eigen::Dynamic, D>> qr(A);
  const Eigen::Matrix<double, D, D> R = qr.matrixQR().template topRows<D>().template triangularView<Eigen::Upper>();
  const Eigen::Matrix<double, D, 1> eigenvalues =
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, D, D>>(R.transpose() * R, Eigen::EigenvaluesOnly)
          .eigenvalues();
  fit.condition = eigenvalues(0) > 0 ? std::sqrt(eigenvalues(D - 1) / eigenvalues(0)) : INFINITY;
  if (!(fit.condition <= max_condition)) return fit;
  // phi = diag(column_scale) R^-1 Q_thin^T, computed as its transpose Q [R^-T diag(column_scale); 0].
  Eigen::MatrixXd padded = Eigen::MatrixXd::Zero(n, D);
  padded.topRows<D>() = R.transpose().template triangularView<Eigen::Lower>().solve(
      Eigen::Matrix<double, D, D>(column_scale.asDiagonal()));
  fit.phi = (qr.householderQ() * padded).transpose();
  fit.ok = true;
  return fit;
}

std::vector<int> two_ring(const MeshTopology& t, int v) {
  std::vector<int> ring = {v};
  for (int w : t.vertex_neighbors[v]) ring.push_back(w);
  const size_t first = ring.size();
  for (size_t i = 1; i < first; ++i)
    for (int w : t.vertex_neighbors[ring[i]])
      if (std::find(ring.begin(), ring.end(), w) == ring.end()) ring.push_back(w);
  return ring;
}

}  // namespace

std::vector<Vec3> vertex_normals(const Vertices& V, const Faces& F, const MeshTopology& topology) {
  std::vector<Vec3> normals(topology.num_vertices);
  std::vector<int> sign;
  for (int v = 0; v < topology.num_vertices; ++v) {
    const auto& faces = topology.vertex_faces[v];
    sign.assign(faces.size(), 0);
    sign[0] = 1;
    // Walk the fan: faces sharing an edge at v get their relative winding (the fan is connected, validated).
    for (bool changed = true; changed;) {
      changed = false;
      for (size_t i = 0; i < faces.size(); ++i) {
        if (sign[i] == 0) continue;
        for (size_t j = 0; j < faces.size(); ++j) {
          if (sign[j] != 0) continue;
          for (int k = 0; k < 3; ++k) {
            const int w = F(faces[i], k);
            if (w == v) continue;
            bool shares = false;
            for (int l = 0; l < 3; ++l) shares |= F(faces[j], l) == w;
            if (shares) {
              sign[j] = sign[i] * relative_winding(F, faces[i], faces[j], v, w);
              changed = true;
              break;
            }
          }
        }
      }
    }
    Vec3 n = Vec3::Zero();
    for (size_t i = 0; i < faces.size(); ++i) n += sign[i] * face_normal_area(V, F, faces[i]);
    // A fan folded flat onto itself has no normal; fall back to the first face's.
    normals[v] = n.norm() > 0 ? n.normalized() : face_normal_area(V, F, faces[0]).normalized();
  }
  return normals;
}

std::vector<LocalFit> local_fits(const Vertices& V, const MeshTopology& topology, const std::vector<Vec3>& normals,
                                 const FitOptions& options) {
  std::vector<LocalFit> fits(topology.num_vertices);
  for (int v = 0; v < topology.num_vertices; ++v) {
    LocalFit& lf = fits[v];
    lf.normal = normals[v];
    const Vec3 p0 = V.row(v);
    tangent_basis(lf.normal, Vec3(V.row(topology.vertex_neighbors[v][0])) - p0, lf.t1, lf.t2);

    std::vector<int> one_ring = {v};
    one_ring.insert(one_ring.end(), topology.vertex_neighbors[v].begin(), topology.vertex_neighbors[v].end());
    std::vector<int> ring2;  // built only when the 1-ring quadratic fit fails
    struct Candidate {
      const std::vector<int>* support;
      bool quadratic;
      FitKind kind;
    };
    const Candidate candidates[] = {{&one_ring, true, FitKind::Quadratic},
                                    {&ring2, true, FitKind::QuadraticTwoRing},
                                    {&one_ring, false, FitKind::Linear},
                                    {&ring2, false, FitKind::LinearTwoRing}};
    Fit fit;
    Eigen::VectorXd height;
    for (const auto& c : candidates) {
      if (c.support == &ring2 && ring2.empty()) ring2 = two_ring(topology, v);
      const int n = static_cast<int>(c.support->size());
      Eigen::VectorXd u(n), w(n);
      height.resize(n);
      for (int i = 0; i < n; ++i) {
        const Vec3 d = Vec3(V.row((*c.support)[i])) - p0;
        u(i) = d.dot(lf.t1);
        w(i) = d.dot(lf.t2);
        height(i) = d.dot(lf.normal);
      }
      fit = c.quadratic ? fit_operator<6>(u, w, options.max_condition) : fit_operator<3>(u, w, options.max_condition);
      lf.condition = fit.condition;
      if (fit.ok) {
        lf.support = *c.support;
        lf.kind = c.kind;
        break;
      }
    }
    if (!fit.ok) throw std::invalid_argument("vertex " + std::to_string(v) + ": no well-conditioned local fit");

    const bool quadratic = lf.kind == FitKind::Quadratic || lf.kind == FitKind::QuadraticTwoRing;
    const int row_u = quadratic ? 3 : 0, row_v = quadratic ? 4 : 1;
    const Eigen::VectorXd w_geom = fit.phi * height;
    const double hu = w_geom(row_u), hv = w_geom(row_v);
    // First fundamental form of chi(u,v) = (u, v, h(u,v)) (DESIGN.md note 1: 1 + h_u^2, not the paper's 1 - w1^2).
    const double E = 1 + hu * hu, Fm = hu * hv, G = 1 + hv * hv, det = E * G - Fm * Fm;
    const Vec3 chi_u = lf.t1 + hu * lf.normal, chi_v = lf.t2 + hv * lf.normal;
    // Eq. 6 with f_u = phi_u f, f_v = phi_v f: W_grad = ((G chi_u - F chi_v) phi_u + (E chi_v - F chi_u) phi_v) / det
    lf.gradient = ((G * chi_u - Fm * chi_v) * fit.phi.row(row_u) + (E * chi_v - Fm * chi_u) * fit.phi.row(row_v)) / det;

    if (quadratic) {
      // Second fundamental form w.r.t. the graph normal (-h_u, -h_v, 1)/W; curvature positive bending away from it.
      const double W = std::sqrt(det);
      Eigen::Matrix2d first, second;
      first << E, Fm, Fm, G;
      second << 2 * w_geom(0) / W, w_geom(1) / W, w_geom(1) / W, 2 * w_geom(2) / W;
      const Eigen::Matrix2d shape = -first.inverse() * second;
      const double tr = shape.trace(), dt = shape.determinant();
      const double disc = std::sqrt(std::max(0.0, tr * tr / 4 - dt));
      lf.k_min = tr / 2 - disc;
      lf.k_max = tr / 2 + disc;
    }
  }
  return fits;
}

}  // namespace segrefine
