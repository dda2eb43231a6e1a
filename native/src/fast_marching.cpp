#include "segrefine/fast_marching.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <stdexcept>

namespace segrefine {
namespace {

enum State : char { kFar = 0, kTentative = 1, kFixedSeed = 2, kAccepted = 3 };

// Faces crossed by the unfolding of one obtuse triangle; a few suffice on any sane mesh.
constexpr int kMaxUnfoldings = 16;

// Margin, relative to the sum of the squared edges, of clearly_acute: rounding in face_update's exact test is about
// 1e-15 of that sum, so a triangle clearly acute here is acute there too.
constexpr double kAcuteMargin = 1e-9;

using Vec2 = Eigen::Vector2d;

double squared_length(const Vertices& V, int a, int b) { return (V.row(a) - V.row(b)).squaredNorm(); }

double cross2(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

// Whether the angle between the edges of squared lengths ac2 and bc2 is acute, beyond doubt, by the law of cosines:
// no square root, so the common acute triangle skips the unfolding and its setup.
bool clearly_acute(double ac2, double bc2, double ab2) { return ac2 + bc2 - ab2 > kAcuteMargin * (ac2 + bc2 + ab2); }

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

// plane_wave_update with p at the origin, q = (len, 0) and c above the x axis: the same arithmetic (the frame is
// the identity, exactly), without the frame's square root and divisions.
double plane_wave_update_on_x_axis(double len, const Vec2& c, double dp, double dq) {
  const double u = (dq - dp) / len;
  if (!(std::abs(u) < 1)) return INFINITY;
  const double v = std::sqrt(1 - u * u);
  const double x_foot = c.x() - c.y() * u / v;
  if (x_foot < 0 || x_foot > len) return INFINITY;
  return dp + u * c.x() + v * c.y();
}

// The corner of f other than a and b, two of its corners: their sum's remainder, without branches (unsigned, so
// that it wraps instead of overflowing).
int third_vertex(const Faces& F, int f, int a, int b) {
  const unsigned sum = static_cast<unsigned>(F(f, 0)) + static_cast<unsigned>(F(f, 1)) + static_cast<unsigned>(F(f, 2));
  return static_cast<int>(sum - static_cast<unsigned>(a) - static_cast<unsigned>(b));
}

int shared_edge(const MeshTopology& t, const Faces& F, int f, int a, int b) {
  for (int k = 0; k < 3; ++k) {
    const int u = F(f, k), w = F(f, (k + 1) % 3);
    if ((u == a && w == b) || (u == b && w == a)) return t.face_edges(f, k);
  }
  return -1;
}

int face_across(const MeshTopology& t, int e, int f) {
  return t.edge_faces(e, 0) == f ? t.edge_faces(e, 1) : t.edge_faces(e, 0);
}

// Min-heap of the tentative vertices keyed by (distance, vertex), one entry each, lowered in place: no stale entries,
// and the vertices come out in the order of a heap of (distance, vertex) pairs (the keys are distinct).
class VertexHeap {
 public:
  using Entry = std::pair<double, int>;
  VertexHeap(std::vector<Entry>& entries, std::vector<int>& slot) : entries_(entries), slot_(slot) {}

  bool empty() const { return entries_.empty(); }
  int top() const { return entries_.front().second; }

  void insert(int v, double d) {
    entries_.emplace_back(d, v);
    sift_up(entries_.size() - 1, entries_.back());
  }

  // v is in the heap and d is below its key.
  void lower(int v, double d) { sift_up(slot_[v], {d, v}); }

  // Bottom-up: the hole at the root follows the smaller children down to a leaf (one comparison a level), then the
  // last entry rises from there, rarely far, since it came from the bottom.
  Entry pop() {
    const Entry top = entries_.front();
    const Entry last = entries_.back();
    entries_.pop_back();
    const size_t n = entries_.size();
    if (n == 0) return top;
    size_t hole = 0;
    for (size_t child = 1; child < n; child = 2 * hole + 1) {
      if (child + 1 < n) child += before(entries_[child + 1], entries_[child]);
      place(hole, entries_[child]);
      hole = child;
    }
    sift_up(hole, last);
    return top;
  }

 private:
  // x < y without branches: which child is smaller is a coin toss, which a branch predictor cannot learn.
  static bool before(const Entry& x, const Entry& y) {
    return (x.first < y.first) | ((x.first == y.first) & (x.second < y.second));
  }

  void place(size_t i, const Entry& e) {
    entries_[i] = e;
    slot_[e.second] = static_cast<int>(i);
  }

  // Puts e at position i or above, moving down the parents larger than e.
  void sift_up(size_t i, const Entry e) {
    while (i > 0) {
      const size_t parent = (i - 1) / 2;
      if (!before(e, entries_[parent])) break;
      place(i, entries_[parent]);
      i = parent;
    }
    place(i, e);
  }

  std::vector<Entry>& entries_;
  std::vector<int>& slot_;
};

// Vertex v's entries of the fan table (FastMarchingWorkspace::fan), in the order of t.vertex_faces[v]. Built on v's
// first acceptance, so a narrow-band march touches the table only where it goes.
void build_fan(const Vertices& V, const Faces& F, const MeshTopology& t, int v, FanFace* fan) {
  for (int i = t.vertex_faces.offsets[v]; i < t.vertex_faces.offsets[v + 1]; ++i) {
    const int f = t.vertex_faces.indices[i];
    const int j = F(f, 0) == v ? 0 : F(f, 1) == v ? 1 : 2;
    const int o0 = F(f, j == 0 ? 1 : 0), o1 = F(f, j == 2 ? 1 : 2);  // in face order
    const double e01 = squared_length(V, o0, o1);
    int across = face_across(t, t.face_edges(f, (j + 1) % 3), f);  // edge (j + 1) % 3 joins o0 and o1
    if (across >= 0) {
      const int c = third_vertex(F, across, o0, o1);
      if (clearly_acute(squared_length(V, o0, c), squared_length(V, o1, c), e01)) across = -1;
    }
    fan[i] = {squared_length(V, v, o0), squared_length(V, v, o1), e01, o0, o1, across};
  }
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
  FanFace* fan;
  std::vector<char>& fan_built;
  VertexHeap heap;

  double squared_length(int a, int b) const { return segrefine::squared_length(V, a, b); }
  double length(int a, int b) const { return (V.row(a) - V.row(b)).norm(); }
  bool known(int v) const { return state[v] == kAccepted; }
  // Whether the march may still lower v's distance.
  bool open(int v) const { return state[v] == kTentative || (state[v] == kFar && (!active || (*active)[v])); }

  void push(int v, double d) {
    if (state[v] == kFar) {
      state[v] = kTentative;
      touched.push_back(v);
      heap.insert(v, d);
    } else {
      heap.lower(v, d);
    }
    distance[v] = d;
  }

  void offer(int v, double candidate) {
    if (candidate < distance[v] && candidate <= max_distance) push(v, candidate);
  }

  // Best distance at the third corner c of face f, whose corner a is known (b may be); ac2, bc2, ab2 are the squared
  // lengths of its edges (from the fan table, or computed for the rare update across an edge).
  double face_update(int f, int a, int b, double ac2, double bc2, double ab2) const {
    const double da = distance[a], ac = std::sqrt(ac2);  // bit for bit length(a, c)
    const bool b_known = known(b);
    // Alone, a gives its edge unless the triangle is obtuse at c (the unfolding may find a vertex to pair a with).
    if (!b_known && clearly_acute(ac2, bc2, ab2)) return da + ac;
    const double ab = std::sqrt(ab2), bc = std::sqrt(bc2);
    double best = da + ac;
    if (b_known) best = std::min(best, distance[b] + bc);
    // Unfold f into the plane: a at the origin, b on the x axis, c above.
    const Vec2 pa(0, 0), pb(ab, 0);
    const double xc = (ac * ac - bc * bc + ab * ab) / (2 * ab);
    const Vec2 pc(xc, std::sqrt(std::max(ac * ac - xc * xc, 0.0)));
    if (b_known) best = std::min(best, plane_wave_update_on_x_axis(ab, pc, da, distance[b]));
    if ((pa - pc).dot(pb - pc) >= 0) return best;
    return std::min(best, obtuse_update(f, a, b, pb, pc, ac, bc));
  }

  // Obtuse at c: unfold the faces across the edge opposite c until a vertex lies in c's acute sector (angles to
  // both ca and cb at most 90 degrees); that vertex splits the triangle into two acute virtual ones.
  double obtuse_update(int f, int a, int b, const Vec2& pb, const Vec2& pc, double ac, double bc) const {
    const Vec2 pa(0, 0);
    double best = INFINITY;
    int p = a, q = b, face = f;
    Vec2 pp = pa, pq = pb, away = pc;
    for (int step = 0; step < kMaxUnfoldings; ++step) {
      const int next = face_across(t, shared_edge(t, F, face, p, q), face);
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
          best = std::min(best, plane_wave_update(pa, pr, pc, distance[a], distance[r]));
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

  // Updates through the faces around v, just accepted.
  void accept(int v) {
    state[v] = kAccepted;
    if (!fan_built[v]) {
      build_fan(V, F, t, v, fan);
      fan_built[v] = 1;
    }
    const int begin = t.vertex_faces.offsets[v], end = t.vertex_faces.offsets[v + 1];
    for (int i = begin; i < end; ++i) {
      const FanFace& face = fan[i];
      const bool open0 = open(face.o0), open1 = open(face.o1);
      if (open0 || open1) {
        const int f = t.vertex_faces.indices[i];
        if (open0) offer(face.o0, face_update(f, v, face.o1, face.v0, face.e01, face.v1));
        if (open1) offer(face.o1, face_update(f, v, face.o0, face.v1, face.e01, face.v0));
      }
      if (face.across >= 0) update_across(face.across, face.o0, face.o1, face.e01);
    }
  }

  // v, just accepted, may be the vertex that splits the triangle `across` the edge (o0, o1) of one of its faces,
  // when that triangle is obtuse at its third corner: its update then depends on v without v being one of its
  // corners. (If it is acute there, its update gives nothing its corners' acceptance did not.)
  void update_across(int across, int o0, int o1, double e01) {
    if (!(known(o0) || known(o1))) return;
    const int c = third_vertex(F, across, o0, o1);
    if (!open(c)) return;
    const int a = known(o0) ? o0 : o1, b = a == o0 ? o1 : o0;
    offer(c, face_update(across, a, b, squared_length(a, c), squared_length(b, c), e01));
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
      const int v = heap.pop().second;
      // The next vertex out is most often the heap's top now: start loading its faces while v is processed.
      if (!heap.empty()) __builtin_prefetch(&fan[t.vertex_faces.offsets[heap.top()]]);
      accept(v);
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
  if (static_cast<int>(workspace.state.size()) != t.num_vertices) {
    workspace.state.assign(t.num_vertices, kFar);
    workspace.heap_slot.resize(t.num_vertices);
  }
  if (workspace.fan_V != &V || workspace.fan_F != &F || workspace.fan_t != &t) {
    // Left uninitialised: the pages of vertices the marches never reach are never touched.
    workspace.fan.reset(new FanFace[t.vertex_faces.indices.size()]);
    workspace.fan_built.assign(t.num_vertices, 0);
    workspace.fan_V = &V;
    workspace.fan_F = &F;
    workspace.fan_t = &t;
  }
  touched.clear();
  workspace.heap.clear();
  VertexHeap heap(workspace.heap, workspace.heap_slot);
  Marcher marcher{
      V,   F, t, active, max_distance, distance, touched, workspace.state, workspace.fan.get(), workspace.fan_built,
      heap};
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

namespace {

// Appends the seeds of face f (see zero_set_seeds), if the zero set meets it.
void append_face_seeds(const Vertices& V, const Faces& F, const Vector& phi, int f,
                       std::vector<std::pair<int, double>>& seeds) {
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
}

// The seeds of zero_set_seeds, unsorted and with a vertex listed once per face it is seeded in: fast_marching keeps
// the smallest, as zero_set_seeds does.
void collect_zero_set_seeds(const Vertices& V, const Faces& F, const Vector& phi, const std::vector<int>* faces,
                            std::vector<std::pair<int, double>>& seeds) {
  if (phi.size() != V.rows()) throw std::invalid_argument("distance_to_zero_set: phi must have one value per vertex");
  seeds.clear();
  if (faces) {
    for (int f : *faces) append_face_seeds(V, F, phi, f, seeds);
  } else {
    for (int f = 0; f < F.rows(); ++f) append_face_seeds(V, F, phi, f, seeds);
  }
}

}  // namespace

std::vector<std::pair<int, double>> zero_set_seeds(const Vertices& V, const Faces& F, const Vector& phi,
                                                   const std::vector<int>* faces) {
  std::vector<std::pair<int, double>> seeds;
  collect_zero_set_seeds(V, F, phi, faces, seeds);
  // One seed per vertex, the smallest distance.
  std::sort(seeds.begin(), seeds.end());
  seeds.erase(std::unique(seeds.begin(), seeds.end(), [](const auto& x, const auto& y) { return x.first == y.first; }),
              seeds.end());
  return seeds;
}

void distance_to_zero_set(const Vertices& V, const Faces& F, const MeshTopology& t, const Vector& phi,
                          const std::vector<int>* faces, double max_distance, const std::vector<char>* active,
                          Vector& distance, std::vector<int>& touched, FastMarchingWorkspace& workspace) {
  collect_zero_set_seeds(V, F, phi, faces, workspace.seeds);
  fast_marching(V, F, t, workspace.seeds, max_distance, active, distance, touched, workspace);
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
