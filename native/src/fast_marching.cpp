#include "segrefine/fast_marching.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <functional>
#include <stdexcept>

namespace segrefine {
namespace {

enum State : char { kFar = 0, kTentative = 1, kFixedSeed = 2, kAccepted = 3 };

// Faces crossed by the unfolding of one obtuse triangle; a few suffice on any sane mesh.
constexpr int kMaxUnfoldings = 16;

using Vec2 = Eigen::Vector2d;

double cross2(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

// The third corner of a triangle with base p -> q (lengths |pr|, |qr|), on the side of the line pq opposite to `away`.
Vec2 place_opposite(const Vec2& p, const Vec2& q, double pr, double qr, const Vec2& away) {
  const Vec2 e = q - p;
  const double len = e.norm();
  const Vec2 ex = e / len, ey(-ex.y(), ex.x());
  const double x = (pr * pr - qr * qr + len * len) / (2 * len);
  const double y = std::sqrt(std::max(pr * pr - x * x, 0.0));
  const double side = cross2(e, away - p) > 0 ? -1.0 : 1.0;
  return p + x * ex + side * y * ey;
}

// Kimmel-Sethian update: the distance at c of the plane wave taking the values dp at p and dq at q (the linear
// interpolant with unit gradient, moving towards c); +INFINITY when no such wave exists or the characteristic that
// reaches c does not come through the segment pq (the update is not upwind).
double plane_wave_update(const Vec2& p, const Vec2& q, const Vec2& c, double dp, double dq) {
  const Vec2 e = q - p;
  const double len = e.norm();
  const Vec2 ex = e / len;
  Vec2 ey(-ex.y(), ex.x());
  if (ey.dot(c - p) < 0) ey = -ey;
  const double u = (dq - dp) / len;  // the wave's speed along pq
  if (!(std::abs(u) < 1)) return INFINITY;
  const double v = std::sqrt(1 - u * u);
  const double xc = ex.dot(c - p), yc = ey.dot(c - p);
  const double x_foot = xc - yc * u / v;  // where the characteristic through c crosses the line pq
  if (x_foot < 0 || x_foot > len) return INFINITY;
  return dp + u * xc + v * yc;
}

int third_vertex(const Faces& F, int f, int a, int b) {
  for (int k = 0; k < 3; ++k)
    if (F(f, k) != a && F(f, k) != b) return F(f, k);
  return -1;
}

int shared_edge(const MeshTopology& t, const Faces& F, int f, int a, int b) {
  for (int k = 0; k < 3; ++k) {
    const int u = F(f, k), w = F(f, (k + 1) % 3);
    if ((u == a && w == b) || (u == b && w == a)) return t.face_edges(f, k);
  }
  return -1;
}

struct Marcher {
  const Vertices& V;
  const Faces& F;
  const MeshTopology& t;
  const std::vector<char>* active;
  double max_distance;
  Vector& distance;
  std::vector<int>& touched;
  std::vector<char>& state;
  std::vector<std::pair<double, int>>& heap;

  double length(int a, int b) const { return (V.row(a) - V.row(b)).norm(); }
  bool known(int v) const { return state[v] == kAccepted; }

  void push(int v, double d) {
    if (state[v] == kFar) {
      state[v] = kTentative;
      touched.push_back(v);
    }
    distance[v] = d;
    heap.emplace_back(d, v);
    std::push_heap(heap.begin(), heap.end(), std::greater<>());
  }

  // Best distance at c through face f, whose corner a is known (b may be).
  double face_update(int f, int c, int a, int b) const {
    const double da = distance[a], ac = length(a, c);
    double best = da + ac;
    if (known(b)) best = std::min(best, distance[b] + length(b, c));
    // Unfold f into the plane: a at the origin, b on the x axis, c above.
    const double ab = length(a, b), bc = length(b, c);
    const Vec2 pa(0, 0), pb(ab, 0);
    const double xc = (ac * ac - bc * bc + ab * ab) / (2 * ab);
    const Vec2 pc(xc, std::sqrt(std::max(ac * ac - xc * xc, 0.0)));
    if (known(b)) best = std::min(best, plane_wave_update(pa, pb, pc, da, distance[b]));
    if ((pa - pc).dot(pb - pc) >= 0) return best;

    // Obtuse at c: unfold the faces across the edge opposite c until a vertex lies in c's acute sector (angles to
    // both ca and cb at most 90 degrees); that vertex splits the triangle into two acute virtual ones.
    int p = a, q = b, face = f;
    Vec2 pp = pa, pq = pb, away = pc;
    for (int step = 0; step < kMaxUnfoldings; ++step) {
      const int e = shared_edge(t, F, face, p, q);
      const int next = t.edge_faces(e, 0) == face ? t.edge_faces(e, 1) : t.edge_faces(e, 0);
      if (next < 0) break;
      const int r = third_vertex(F, next, p, q);
      const Vec2 pr = place_opposite(pp, pq, length(p, r), length(q, r), away);
      const Vec2 cr = pr - pc;
      if (known(r) && cross2(pp - pc, cr) * cross2(cr, pq - pc) >= 0)
        best = std::min(best, distance[r] + cr.norm());  // r seen through pq: c -> r is a path inside the strip
      // Sector test with a tolerance: a vertex on its boundary (a right angle, common on sheared grids) must count.
      const double slack = 1e-9 * cr.norm();
      const bool toward_a = cr.dot(pb - pc) < -slack * bc, toward_b = cr.dot(pa - pc) < -slack * ac;
      if (!toward_a && !toward_b) {
        if (known(r)) {  // r splits the triangle into two virtual ones, acute at c
          best = std::min(best, plane_wave_update(pa, pr, pc, da, distance[r]));
          if (known(b)) best = std::min(best, plane_wave_update(pr, pb, pc, distance[r], distance[b]));
        }
        break;
      }
      face = next;
      if (toward_a) {  // the sector passes between r and q
        away = pp;
        p = r;
        pp = pr;
      } else {
        away = pq;
        q = r;
        pq = pr;
      }
    }
    return best;
  }

  void run(const std::vector<std::pair<int, double>>& seeds) {
    for (const auto& [v, d] : seeds) {
      if (v < 0 || v >= t.num_vertices) throw std::invalid_argument("fast_marching: seed vertex out of range");
      if (!(d >= 0)) throw std::invalid_argument("fast_marching: seed distances must be non-negative");
      if ((active && !(*active)[v]) || d > max_distance) continue;
      if (state[v] == kFixedSeed && distance[v] <= d) continue;
      push(v, d);
      state[v] = kFixedSeed;
    }
    while (!heap.empty()) {
      std::pop_heap(heap.begin(), heap.end(), std::greater<>());
      const auto [d, v] = heap.back();
      heap.pop_back();
      if (state[v] == kAccepted || d > distance[v]) continue;  // stale entry
      state[v] = kAccepted;
      for (int f : t.vertex_faces[v]) {
        int others[2], n = 0;
        for (int k = 0; k < 3; ++k)
          if (F(f, k) != v) others[n++] = F(f, k);
        for (int i = 0; i < 2; ++i) {
          const int w = others[i];
          if (state[w] == kAccepted || state[w] == kFixedSeed || (active && !(*active)[w])) continue;
          const double candidate = face_update(f, w, v, others[1 - i]);
          if (candidate < distance[w] && candidate <= max_distance) push(w, candidate);
        }
        // v may be the vertex that splits the obtuse triangle across its opposite edge: that triangle's update
        // depends on v without v being one of its corners.
        const int e = shared_edge(t, F, f, others[0], others[1]);
        const int across = t.edge_faces(e, 0) == f ? t.edge_faces(e, 1) : t.edge_faces(e, 0);
        if (across < 0 || !(known(others[0]) || known(others[1]))) continue;
        const int c = third_vertex(F, across, others[0], others[1]);
        if (state[c] == kAccepted || state[c] == kFixedSeed || (active && !(*active)[c])) continue;
        const int a = known(others[0]) ? others[0] : others[1];
        const double candidate = face_update(across, c, a, a == others[0] ? others[1] : others[0]);
        if (candidate < distance[c] && candidate <= max_distance) push(c, candidate);
      }
    }
  }
};

void check_inputs(const Vertices& V, const MeshTopology& t, const std::vector<char>* active, const Vector& distance) {
  if (V.rows() != t.num_vertices) throw std::invalid_argument("fast_marching: V does not match the topology");
  if (active && static_cast<int>(active->size()) != t.num_vertices)
    throw std::invalid_argument("fast_marching: active mask must have one entry per vertex");
  if (distance.size() != t.num_vertices)
    throw std::invalid_argument("fast_marching: distance must have one entry per vertex");
}

}  // namespace

void fast_marching(const Vertices& V, const Faces& F, const MeshTopology& t,
                   const std::vector<std::pair<int, double>>& seeds, double max_distance,
                   const std::vector<char>* active, Vector& distance, std::vector<int>& touched,
                   FastMarchingWorkspace& workspace) {
  check_inputs(V, t, active, distance);
  if (static_cast<int>(workspace.state.size()) != t.num_vertices) workspace.state.assign(t.num_vertices, kFar);
  touched.clear();
  workspace.heap.clear();
  Marcher marcher{V, F, t, active, max_distance, distance, touched, workspace.state, workspace.heap};
  marcher.run(seeds);
  for (int v : touched) workspace.state[v] = kFar;
}

Vector fast_marching(const Vertices& V, const Faces& F, const MeshTopology& t,
                     const std::vector<std::pair<int, double>>& seeds, double max_distance,
                     const std::vector<char>* active) {
  Vector distance = Vector::Constant(t.num_vertices, INFINITY);
  std::vector<int> touched;
  FastMarchingWorkspace workspace;
  fast_marching(V, F, t, seeds, max_distance, active, distance, touched, workspace);
  return distance;
}

std::vector<std::pair<int, double>> zero_set_seeds(const Vertices& V, const Faces& F, const Vector& phi,
                                                   const std::vector<int>* faces) {
  if (phi.size() != V.rows()) throw std::invalid_argument("distance_to_zero_set: phi must have one value per vertex");
  std::vector<std::pair<int, double>> seeds;
  auto visit = [&](int f) {
    int positive = 0, negative = 0;
    for (int k = 0; k < 3; ++k) {
      const double p = phi[F(f, k)];
      positive += p > 0;
      negative += p < 0;
      if (p == 0) seeds.emplace_back(F(f, k), 0.0);
    }
    // The zero set crosses the face as a segment when phi takes both signs, or lies on an edge when two corners are 0.
    if (!(positive && negative) && positive + negative != 1) return;
    // Distance in the face's plane to the line carrying the segment, |phi| / |grad phi| of the face's linear phi:
    // it equals the distance to the segment when the foot of the perpendicular falls inside the segment, and keeps
    // the two ends of every crossed edge in the ratio of their phi values, so that reinitialising does not slide the
    // crossings along the edges (the segment's endpoint distance would, by up to 5% of the edge on a regular grid).
    const Vec3 x0 = V.row(F(f, 0)), x1 = V.row(F(f, 1)), x2 = V.row(F(f, 2));
    const Vec3 normal = (x1 - x0).cross(x2 - x0);  // |normal| = 2 * area
    const Vec3 gradient = (phi[F(f, 0)] * normal.cross(x2 - x1) + phi[F(f, 1)] * normal.cross(x0 - x2) +
                           phi[F(f, 2)] * normal.cross(x1 - x0)) /
                          normal.squaredNorm();
    const double gradient_norm = gradient.norm();
    for (int k = 0; k < 3; ++k)
      if (phi[F(f, k)] != 0) seeds.emplace_back(F(f, k), std::abs(phi[F(f, k)]) / gradient_norm);
  };
  if (faces) {
    for (int f : *faces) visit(f);
  } else {
    for (int f = 0; f < F.rows(); ++f) visit(f);
  }
  // One seed per vertex, the smallest distance.
  std::sort(seeds.begin(), seeds.end());
  seeds.erase(std::unique(seeds.begin(), seeds.end(), [](const auto& x, const auto& y) { return x.first == y.first; }),
              seeds.end());
  return seeds;
}

void distance_to_zero_set(const Vertices& V, const Faces& F, const MeshTopology& t, const Vector& phi,
                          const std::vector<int>* faces, double max_distance, const std::vector<char>* active,
                          Vector& distance, std::vector<int>& touched, FastMarchingWorkspace& workspace) {
  fast_marching(V, F, t, zero_set_seeds(V, F, phi, faces), max_distance, active, distance, touched, workspace);
}

Vector distance_to_zero_set(const Vertices& V, const Faces& F, const MeshTopology& t, const Vector& phi,
                            double max_distance, const std::vector<char>* active) {
  Vector distance = Vector::Constant(t.num_vertices, INFINITY);
  std::vector<int> touched;
  FastMarchingWorkspace workspace;
  distance_to_zero_set(V, F, t, phi, nullptr, max_distance, active, distance, touched, workspace);
  return distance;
}

}  // namespace segrefine
