#include "segrefine/local_fit.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace segrefine {
namespace {

Vec3 face_normal_area(const Vertices& V, const Faces& F, int f) {
  const Vec3 a = V.row(F(f, 0)), b = V.row(F(f, 1)), c = V.row(F(f, 2));
  return 0.5 * (b - a).cross(c - a);
}

// Basis (t1, t2) of the plane orthogonal to n, deterministic: t1 from the first neighbour's direction.
void tangent_basis(const Vec3& n, const Vec3& towards, Vec3& t1, Vec3& t2) {
  Vec3 d = towards - towards.dot(n) * n;
  if (d.norm() < 1e-12 * (towards.norm() + 1e-300)) d = n.unitOrthogonal();
  t1 = d.normalized();
  t2 = n.cross(t1);
}

// Support points in the centre's frame: tangent coordinates (u, v) and height h. Buffers reused across vertices.
struct LocalPoints {
  std::vector<double> u, v, h;
  int size() const { return static_cast<int>(u.size()); }
};

// First fundamental form of chi(u,v) = (u, v, h(u,v)) (numerical note 1: 1 + h_u^2, not the paper's 1 - w1^2).
struct FirstForm {
  FirstForm(double hu, double hv) : E(1 + hu * hu), F(hu * hv), G(1 + hv * hv), det(E * G - F * F) {}
  double E, F, G, det;
};

// One candidate fit: whether it is well-conditioned, and then the height's coefficients (paper's order).
struct Solution {
  bool ok = false;
  Eigen::Matrix<double, 6, 1> coefficients = Eigen::Matrix<double, 6, 1>::Zero();
};

// Whether the 2-norm condition number of the triangular R, sqrt(lambda_max / lambda_min) of R^T R, is at most
// max_condition. The Frobenius one, ||R||_F ||R^-1||_F, bounds it from above (by at most a factor D) and costs a
// small triangular inverse, where the eigenvalue solve costs about 20 times as much: typical fits (condition 5-50)
// are accepted by the bound, and the solve decides only the rest.
template <int D>
bool well_conditioned(const Eigen::Matrix<double, D, D>& R, double max_condition) {
  // Column j of R^-1 by back substitution (Eigen's matrix solve takes its blocked, dynamic-size path here).
  double inverse_norm2 = 0;
  Eigen::Matrix<double, D, 1> x;
  for (int j = 0; j < D; ++j) {
    x(j) = 1 / R(j, j);
    for (int i = j - 1; i >= 0; --i) x(i) = -R.row(i).segment(i + 1, j - i).dot(x.segment(i + 1, j - i)) / R(i, i);
    inverse_norm2 += x.head(j + 1).squaredNorm();
  }
  if (R.norm() * std::sqrt(inverse_norm2) <= max_condition) return true;  // false for a singular R (inf or NaN)
  const Eigen::Matrix<double, D, 1> eigenvalues =
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, D, D>>(R.transpose() * R, Eigen::EigenvaluesOnly)
          .eigenvalues();
  return eigenvalues(0) > 0 && std::sqrt(eigenvalues(D - 1) / eigenvalues(0)) <= max_condition;
}

// Least-squares fit of Eq. 7 (linear: D = 3) or Eq. 8 (quadratic: D = 6), rows in the paper's order, with at most
// MaxRows points (Eigen::Dynamic: any number), so that the common supports live on the stack.
// u, v are scaled by the support radius before solving, which makes the condition number scale-free.
// A = Q R (Householder): the condition number of A is that of the D x D factor R (see well_conditioned). The fit's
// pseudo-inverse is phi = diag(scale) R^-1 Q_thin^T; only the two rows the gradient needs are formed (as
// Q [R^-T s_r e_r; 0]) and only when `weights` is given.
template <int D, int MaxRows>
Solution solve(const LocalPoints& p, const LocalFit& frame, double max_condition, std::vector<double>* weights) {
  using Design = Eigen::Matrix<double, Eigen::Dynamic, D, Eigen::ColMajor, MaxRows, D>;
  using Column = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, MaxRows, 1>;
  const int n = p.size();
  Solution out;
  if (n < D) return out;
  const Eigen::Map<const Column> u(p.u.data(), n), v(p.v.data(), n), h(p.h.data(), n);
  const double radius = std::max(std::sqrt((u.array().square() + v.array().square()).maxCoeff()), 1e-300);
  const Column su = u / radius, sv = v / radius;
  Design A(n, D);
  Eigen::Matrix<double, D, 1> scale;
  if constexpr (D == 6) {
    A << su.cwiseProduct(su), su.cwiseProduct(sv), sv.cwiseProduct(sv), su, sv, Column::Ones(n);
    scale << 1 / (radius * radius), 1 / (radius * radius), 1 / (radius * radius), 1 / radius, 1 / radius, 1;
  } else {
    A << su, sv, Column::Ones(n);
    scale << 1 / radius, 1 / radius, 1;
  }
  const Eigen::HouseholderQR<Design> qr(A);
  const Eigen::Matrix<double, D, D> R = qr.matrixQR().template topRows<D>().template triangularView<Eigen::Upper>();
  if (!well_conditioned(R, max_condition)) return out;
  out.ok = true;
  const Column qth = qr.householderQ().transpose() * h;
  const Eigen::Matrix<double, D, 1> c = R.template triangularView<Eigen::Upper>().solve(qth.template head<D>());
  out.coefficients.template head<D>() = scale.cwiseProduct(c);
  if (!weights) return out;

  const int row_u = D - 3, row_v = D - 2;
  const double hu = out.coefficients(row_u), hv = out.coefficients(row_v);
  const FirstForm I(hu, hv);
  const Vec3 chi_u = frame.t1 + hu * frame.normal, chi_v = frame.t2 + hv * frame.normal;
  Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::ColMajor, MaxRows, 2> padded =
      Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::ColMajor, MaxRows, 2>::Zero(n, 2);
  Eigen::Matrix<double, D, 2> picked = Eigen::Matrix<double, D, 2>::Zero();
  picked(row_u, 0) = scale(row_u);
  picked(row_v, 1) = scale(row_v);
  padded.template topRows<D>() = R.transpose().template triangularView<Eigen::Lower>().solve(picked);
  const auto phi_t = (qr.householderQ() * padded).eval();  // n x 2: phi_u^T, phi_v^T
  // Eq. 6 with f_u = phi_u f, f_v = phi_v f: W_grad = ((G chi_u - F chi_v) phi_u + (E chi_v - F chi_u) phi_v) / det
  weights->resize(3 * static_cast<size_t>(n));
  Eigen::Map<Eigen::Matrix3Xd>(weights->data(), 3, n) = ((I.G * chi_u - I.F * chi_v) * phi_t.col(0).transpose() +
                                                         (I.E * chi_v - I.F * chi_u) * phi_t.col(1).transpose()) /
                                                        I.det;
  return out;
}

template <int D>
Solution solve_any(const LocalPoints& p, const LocalFit& frame, double max_condition, std::vector<double>* weights) {
  constexpr int stack_rows = 24;  // 1-rings up to valence 23 and most 2-rings
  return p.size() <= stack_rows ? solve<D, stack_rows>(p, frame, max_condition, weights)
                                : solve<D, Eigen::Dynamic>(p, frame, max_condition, weights);
}

// Points of a 2-ring support at most, and the valence beyond which a neighbour's own neighbours are not gathered. A
// neighbour at the centre of a wide fan (a disc triangulated around one vertex) would put the whole fan into the
// 2-ring of each of its rim vertices: thousands of points, no longer local, and O(n^2) work over the fan (a fan of
// 5000 faces took 11 s to fit). PSB meshes' 2-rings have at most 57 points, their widest fan 47 faces.
constexpr size_t kMaxTwoRing = 64;

// Marks of the vertices already in a ring being built, by stamp: no clearing per vertex.
struct RingMarks {
  std::vector<int> stamp;
  int current = 0;
};

// The centre v, then its 1-ring, then the rest of its 2-ring (first-seen order) through the neighbours of valence
// up to kMaxTwoRing; beyond kMaxTwoRing points, the centre and the kMaxTwoRing - 1 others nearest to it (ties by
// index), in that order.
void two_ring(const Vertices& V, const MeshTopology& t, int v, RingMarks& marks, std::vector<int>& ring,
              std::vector<std::pair<double, int>>& by_distance) {
  if (marks.stamp.size() != static_cast<size_t>(t.num_vertices)) marks.stamp.assign(t.num_vertices, 0);
  const int stamp = ++marks.current;
  ring.assign(1, v);
  marks.stamp[v] = stamp;
  for (int w : t.vertex_neighbors[v]) {
    ring.push_back(w);
    marks.stamp[w] = stamp;
  }
  const size_t first = ring.size();
  for (size_t i = 1; i < first; ++i) {
    if (t.vertex_neighbors[ring[i]].size() > kMaxTwoRing) continue;
    for (int w : t.vertex_neighbors[ring[i]])
      if (marks.stamp[w] != stamp) {
        marks.stamp[w] = stamp;
        ring.push_back(w);
      }
  }
  if (ring.size() <= kMaxTwoRing) return;
  const Vec3 centre = V.row(v);
  by_distance.clear();
  for (size_t i = 1; i < ring.size(); ++i)
    by_distance.emplace_back((Vec3(V.row(ring[i])) - centre).squaredNorm(), ring[i]);
  std::nth_element(by_distance.begin(), by_distance.begin() + (kMaxTwoRing - 2), by_distance.end());
  const std::pair<double, int> last = by_distance[kMaxTwoRing - 2];
  size_t kept = 1;
  for (size_t i = 1; i < ring.size(); ++i) {
    const std::pair<double, int> key((Vec3(V.row(ring[i])) - centre).squaredNorm(), ring[i]);
    if (!(last < key)) ring[kept++] = ring[i];
  }
  ring.resize(kept);
}

void one_ring(const MeshTopology& t, int v, std::vector<int>& ring) {
  ring.assign(1, v);
  ring.insert(ring.end(), t.vertex_neighbors[v].begin(), t.vertex_neighbors[v].end());
}

void local_points(const Vertices& V, const std::vector<int>& support, const LocalFit& frame, LocalPoints& p) {
  const Vec3 p0 = V.row(support[0]);
  p.u.resize(support.size());
  p.v.resize(support.size());
  p.h.resize(support.size());
  for (size_t i = 0; i < support.size(); ++i) {
    const Vec3 d = Vec3(V.row(support[i])) - p0;
    p.u[i] = d.dot(frame.t1);
    p.v[i] = d.dot(frame.t2);
    p.h[i] = d.dot(frame.normal);
  }
}

// Principal curvatures of the quadratic fit h = w0 u^2 + w1 uv + w2 v^2 + w3 u + w4 v + w5.
void principal_curvatures(const Eigen::Matrix<double, 6, 1>& w, LocalFit& fit) {
  const FirstForm I(w(3), w(4));
  // Second fundamental form w.r.t. the graph normal (-h_u, -h_v, 1)/W; curvature positive bending away from it.
  const double W = std::sqrt(I.det);
  Eigen::Matrix2d first, second;
  first << I.E, I.F, I.F, I.G;
  second << 2 * w(0) / W, w(1) / W, w(1) / W, 2 * w(2) / W;
  const Eigen::Matrix2d shape = -first.inverse() * second;
  const double tr = shape.trace(), dt = shape.determinant();
  const double disc = std::sqrt(std::max(0.0, tr * tr / 4 - dt));
  fit.k_min = tr / 2 - disc;
  fit.k_max = tr / 2 + disc;
}

// Scratch of the fits, reused across vertices: no allocation per vertex once the largest support has been seen.
struct FitScratch {
  std::vector<int> ring1, ring2;
  RingMarks marks;
  std::vector<std::pair<double, int>> by_distance;
  LocalPoints points;
  std::vector<double> weights;  // 3 by #support, column-major
};

// Fits vertex v (frame, kind, curvatures); returns the chosen support (one of scratch's rings).
const std::vector<int>& fit_vertex(const Vertices& V, const MeshTopology& t, int v, const Vec3& normal,
                                   const FitOptions& options, bool with_weights, FitScratch& s, LocalFit& fit) {
  fit.normal = normal;
  tangent_basis(normal, Vec3(V.row(t.vertex_neighbors[v][0])) - Vec3(V.row(v)), fit.t1, fit.t2);
  one_ring(t, v, s.ring1);
  s.ring2.clear();  // built only when the 1-ring quadratic fit fails
  struct Candidate {
    std::vector<int>* support;
    bool quadratic;
    FitKind kind;
  };
  const Candidate candidates[] = {{&s.ring1, true, FitKind::Quadratic},
                                  {&s.ring2, true, FitKind::QuadraticTwoRing},
                                  {&s.ring1, false, FitKind::Linear},
                                  {&s.ring2, false, FitKind::LinearTwoRing}};
  std::vector<double>* weights = with_weights ? &s.weights : nullptr;
  for (const auto& c : candidates) {
    if (c.support == &s.ring2 && s.ring2.empty()) two_ring(V, t, v, s.marks, s.ring2, s.by_distance);
    local_points(V, *c.support, fit, s.points);
    const Solution solution = c.quadratic ? solve_any<6>(s.points, fit, options.max_condition, weights)
                                          : solve_any<3>(s.points, fit, options.max_condition, weights);
    if (!solution.ok) continue;
    fit.kind = c.kind;
    if (c.quadratic) principal_curvatures(solution.coefficients, fit);
    return *c.support;
  }
  throw std::invalid_argument("vertex " + std::to_string(v) +
                              ": no well-conditioned local fit (its neighbours lie nearly on a line, as next to the "
                              "centre of a fan of very thin triangles; remesh there)");
}

}  // namespace

std::vector<Vec3> vertex_normals(const Vertices& V, const Faces& F, const MeshTopology& topology) {
  std::vector<Vec3> normals(topology.num_vertices);
  FanWalk walk;  // the fan is connected (validated), so every face gets its winding relative to the first
  for (int v = 0; v < topology.num_vertices; ++v) {
    const IndexRange faces = topology.vertex_faces[v];
    walk(topology, F, v);
    const std::vector<int>& sign = walk.winding;
    Vec3 n = Vec3::Zero();
    for (size_t i = 0; i < faces.size(); ++i) n += sign[i] * face_normal_area(V, F, faces[i]);
    // A fan folded flat onto itself has no normal; fall back to the first face's.
    normals[v] = n.norm() > 0 ? n.normalized() : face_normal_area(V, F, faces[0]).normalized();
  }
  return normals;
}

size_t expected_support_total(const Vertices& V, const MeshTopology& topology) {
  size_t total = 0;
  std::vector<int> ring;
  RingMarks marks;
  std::vector<std::pair<double, int>> by_distance;
  for (int v = 0; v < topology.num_vertices; ++v) {
    const size_t ring1 = topology.vertex_neighbors[v].size() + 1;
    if (ring1 >= 6 && !topology.is_boundary_vertex[v]) {
      total += ring1;
    } else {
      two_ring(V, topology, v, marks, ring, by_distance);
      total += ring.size();
    }
  }
  return total;
}

LocalFits local_fits(const Vertices& V, const MeshTopology& topology, const std::vector<Vec3>& normals,
                     const FitOptions& options, const GradientSink& gradient_sink) {
  const int n = topology.num_vertices;
  std::vector<LocalFit> fits(n);
  auto supports = std::make_shared<Adjacency>();
  supports->offsets.reserve(n + 1);
  supports->indices.reserve(expected_support_total(V, topology));
  FitScratch scratch;
  for (int v = 0; v < n; ++v) {
    LocalFit& fit = fits[v];
    const std::vector<int>& support =
        fit_vertex(V, topology, v, normals[v], options, static_cast<bool>(gradient_sink), scratch, fit);
    supports->indices.insert(supports->indices.end(), support.begin(), support.end());
    supports->offsets.push_back(static_cast<int>(supports->indices.size()));
    if (gradient_sink) {
      fit.support = IndexRange(support.data(), support.data() + support.size());
      gradient_sink(v, fit, Eigen::Map<const Eigen::Matrix3Xd>(scratch.weights.data(), 3, support.size()));
    }
  }
  // The CSR has stopped growing: point every fit at its row.
  for (int v = 0; v < n; ++v) fits[v].support = (*supports)[v];
  return LocalFits(std::move(fits), std::move(supports));
}

}  // namespace segrefine
