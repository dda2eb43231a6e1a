#include "segrefine/level_set_flow.h"

#include <Eigen/Geometry>

#include "segrefine/cpu_clock.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <iomanip>
#include <sstream>
#include <stdexcept>

namespace segrefine {
namespace {

// Explicit Euler is stable for dt * lambda <= 2; vertices whose Gershgorin bound gives dt * bound above this (10%
// margin) get their lumped mass scaled to bring it back.
constexpr double kMassScaling = 1.8;
// The automatic step is stable at this fraction of the vertices; in the explicit scheme the stiffer ones get their
// mass scaled (they move slower, the steady state is the same). At the median, half the vertices run at their
// bound and strongly distorted meshes lose stability where |grad phi| varies across a vertex's faces (J rose 5%
// in a period).
constexpr double kStablePercentile = 0.95;
// ... but the step is never below the median vertex's stable step over this factor: on graded meshes (CAD models
// with long slivers, the poles of a surface of revolution) the 95th percentile is 10x the median or more, and the
// flow would need that many more steps. Up to a third of the vertices then get their mass scaled (each runs at
// its own stable rate: local time stepping; PSB 341/342 reach their stationary state in 900-2500 steps instead of
// not at all in 5000).
constexpr double kMaxStiffnessOverMedian = 3.0;

// Gradients of the three hat functions of face f (constant on it), and its area.
double hat_gradients(const Vertices& V, const Faces& F, int f, Vec3 basis[3]) {
  const Vec3 p[3] = {V.row(F(f, 0)), V.row(F(f, 1)), V.row(F(f, 2))};
  const Vec3 normal = (p[1] - p[0]).cross(p[2] - p[0]);
  const double area = 0.5 * normal.norm();
  const Vec3 unit = normal / (2 * area);
  for (int c = 0; c < 3; ++c) basis[c] = unit.cross(p[(c + 2) % 3] - p[(c + 1) % 3]) / (2 * area);
  return area;
}

}  // namespace

LevelSetFlow::LevelSetFlow(const Vertices& V, const Faces& F, const DifferentialOperators& ops, const Vector& g,
                           const IntVector& vertex_phases, int num_phases, const FlowOptions& options,
                           std::vector<char> balloon_phase, FlowConstraints constraints)
    : V_(V),
      F_(F),
      ops_(ops),
      g_(g),
      options_(options),
      num_phases_(num_phases),
      balloon_phase_(std::move(balloon_phase)),
      constraints_(std::move(constraints)),
      vertex_phases_(vertex_phases) {
  const int n = ops.topology.num_vertices;
  if (options.band_rings < 3) throw std::invalid_argument("band_rings must be at least 3");
  if (options.reinit_interval < 1) throw std::invalid_argument("reinit_interval must be at least 1");
  if (!(options.time_step >= 0) || !std::isfinite(options.time_step))
    throw std::invalid_argument("time_step must be finite and non-negative (0 = automatic)");
  if (!std::isfinite(options.balloon)) throw std::invalid_argument("balloon must be finite");
  if (!(options.explicit_stability > 0 && options.explicit_stability <= 1))
    throw std::invalid_argument("explicit_stability must lie in (0, 1]");
  if (!(options.epsilon > 0)) throw std::invalid_argument("epsilon must be positive");
  if (g.size() != n) throw std::invalid_argument("indicator g must have one value per vertex");
  if (balloon_phase_.empty()) balloon_phase_.assign(num_phases, 1);
  if (!constraints_.free_vertices.empty() && static_cast<int>(constraints_.free_vertices.size()) != n)
    throw std::invalid_argument("free_vertices must have one flag per vertex");
  if (constraints_.fidelity.size() != 0 &&
      (constraints_.fidelity.size() != n || constraints_.reference_phases.size() != n))
    throw std::invalid_argument("the fidelity term needs a rate and a reference phase per vertex");

  double max_edge = 0;
  for (Eigen::Index e = 0; e < ops.topology.edges.rows(); ++e) {
    const double length = (V.row(ops.topology.edges(e, 0)) - V.row(ops.topology.edges(e, 1))).norm();
    mean_edge_ += length;
    max_edge = std::max(max_edge, length);
  }
  mean_edge_ /= static_cast<double>(ops.topology.edges.rows());
  reach_ = (options.band_rings + 3) * max_edge;

  phase_size_.assign(num_phases, 0);
  phase_moved_.assign(num_phases, 0);
  for (int v = 0; v < n; ++v) {
    if (vertex_phases(v) < 0 || vertex_phases(v) >= num_phases)
      throw std::invalid_argument("vertex_phases must lie in 0 .. num_phases - 1");
    ++phase_size_[vertex_phases(v)];
  }
  local_index_.assign(n, -1);
  face_index_.assign(ops.topology.num_faces, -1);
  active_.assign(n, 0);
  shared_.assign(n, 0);
  band_slot_.assign(n, -1);
  phi_scratch_ = Vector::Zero(n);
  distance_scratch_ = Vector::Constant(n, INFINITY);
  row_bound_ = p1_row_bounds();
  dt_ = options.time_step > 0 ? options.time_step : automatic_time_step();
  // Mass scaling changes how the stiffest vertices move on the way (not where the flow settles), so it only comes
  // with the automatic step; a caller's time_step gets the plain dynamics and must be stable itself.
  mass_scaling_ = options.scheme == Scheme::Explicit && options.divergence == Divergence::Weak && options.time_step == 0;
  if (mass_scaling_)
    for (Eigen::Index v = 0; v < row_bound_.size(); ++v) mass_scaled_ += dt_ * row_bound_(v) > kMassScaling;
  bands_.resize(num_phases);
  reinitialise();
}

double LevelSetFlow::automatic_time_step() const {
  // Stable for all but the stiffest 5% of vertices (slivers); in the explicit scheme those get their lumped mass
  // scaled up (see build_band), which slows them without moving the steady state.
  std::vector<double> bounds(row_bound_.data(), row_bound_.data() + row_bound_.size());
  const size_t q = static_cast<size_t>(kStablePercentile * (bounds.size() - 1));
  std::nth_element(bounds.begin(), bounds.begin() + q, bounds.end());
  double stiff = bounds[q];
  if (options_.scheme == Scheme::SemiImplicit) return options_.semi_implicit_scale * 2 / stiff;
  if (options_.divergence == Divergence::Weak) {  // the mass scaling keeps the stiffer vertices stable
    const size_t m = bounds.size() / 2;
    std::nth_element(bounds.begin(), bounds.begin() + m, bounds.begin() + q);
    stiff = std::min(stiff, kMaxStiffnessOverMedian * bounds[m]);
  }
  const double stable = 2 / stiff;
  // The paper's rule needs the total curve length: about one mean edge per face where phases meet.
  int crossed = 0;
  for (Eigen::Index f = 0; f < F_.rows(); ++f)
    crossed += vertex_phases_(F_(f, 0)) != vertex_phases_(F_(f, 1)) || vertex_phases_(F_(f, 1)) != vertex_phases_(F_(f, 2));
  const double length = crossed * mean_edge_;
  return std::min(length * length / 100, options_.explicit_stability * stable);
}

// Per vertex, the Gershgorin bound sum_j |K_ij| / M_i on the eigenvalues of the P1 Laplacian M^-1 K: an explicit
// curvature-flow step at vertex i is stable for dt <= 2 / bound (with g <= 1 and |grad phi| ~ 1). On PSB meshes the
// largest bound is within 2x of the largest eigenvalue.
Vector LevelSetFlow::p1_row_bounds() const {
  const int n = ops_.topology.num_vertices;
  Vector row_sum = Vector::Zero(n), lumped = Vector::Zero(n);
  for (Eigen::Index f = 0; f < F_.rows(); ++f) {
    Vec3 basis[3];
    const double area = hat_gradients(V_, F_, static_cast<int>(f), basis);
    for (int a = 0; a < 3; ++a) {
      lumped(F_(f, a)) += area / 3;
      for (int b = 0; b < 3; ++b) row_sum(F_(f, a)) += area * std::abs(basis[a].dot(basis[b]));
    }
  }
  return row_sum.cwiseQuotient(lumped);
}

int LevelSetFlow::evolved_rows() const {
  int rows = 0;
  for (const auto& band : bands_)
    rows += options_.divergence == Divergence::Weak ? static_cast<int>(band.evolved.size()) : band.updated_rows;
  return rows;
}

int LevelSetFlow::mirrored_rows() const {
  int rows = 0;
  for (const auto& band : bands_) rows += static_cast<int>(band.mirrored.size());
  return rows;
}

double LevelSetFlow::phi(int v, int phase) const {
  const int slot = band_slot_[v];
  if (slot >= 0) {
    for (int e = entry_offset_[slot]; e < entry_offset_[slot + 1]; ++e)
      if (bands_[entry_band_[e]].phase == phase) return bands_[entry_band_[e]].phi(entry_local_[e]);
  }
  return vertex_phases_(v) == phase ? -reach_ : reach_;
}

void LevelSetFlow::reinitialise() {
  const auto& t = ops_.topology;
  // Faces where phases meet. The curves moved less than a band since the last rebuild, so only band faces can be
  // crossed; the first build looks at every face.
  std::vector<std::vector<int>> crossing(num_phases_);
  auto visit_face = [&](int f) {
    const int a = vertex_phases_(F_(f, 0)), b = vertex_phases_(F_(f, 1)), c = vertex_phases_(F_(f, 2));
    if (a == b && b == c) return;
    crossing[a].push_back(f);
    if (b != a) crossing[b].push_back(f);
    if (c != a && c != b) crossing[c].push_back(f);
  };
  if (!initialised_) {
    for (int f = 0; f < t.num_faces; ++f) visit_face(f);
  } else {
    for (int v : band_vertices_)
      for (int f : t.vertex_faces[v]) {
        int first = -1;  // visit each face once: from its first corner that lies in a band
        for (int k = 0; k < 3 && first < 0; ++k)
          if (band_slot_[F_(f, k)] >= 0) first = F_(f, k);
        if (first == v) visit_face(f);
      }
  }

  // Values of each phase at the corners of its crossed faces, read before the bands are replaced. Signs follow
  // the phases (after a projection they agree; ties at exactly zero are nudged to the vertex's side).
  std::vector<std::vector<std::pair<int, double>>> corner_values(num_phases_);
  for (int p = 0; p < num_phases_; ++p) {
    std::sort(crossing[p].begin(), crossing[p].end());
    for (int f : crossing[p])
      for (int k = 0; k < 3; ++k) {
        const int v = F_(f, k);
        const bool inside = vertex_phases_(v) == p;
        double value = initialised_ ? phi(v, p) : (inside ? -1.0 : 1.0) * 0.5 * mean_edge_;
        const double tiny = 1e-12 * mean_edge_;
        value = inside ? std::min(value, -tiny) : std::max(value, tiny);
        corner_values[p].emplace_back(v, value);
      }
  }

  // Rebuild a phase's band (and its operators) only when its front has moved two rings or more from where the band
  // was centred; otherwise recompute the distances on the band as it is. Phases that gained or lost their boundary
  // gain or lose their band.
  const bool all = !initialised_;  // an exhausted band has its phase marked as moved (project)
  band_exhausted_ = false;
  bool rebuilt = all;
  // Bands stay in place, one slot per phase (Eigen 3.4's SparseMatrix has no move constructor: moving a band
  // would copy its operators).
  for (int p = 0; p < num_phases_; ++p) {
    Band& band = bands_[p];
    const bool has_band = !band.vertices.empty();
    if (has_band && !all && !crossing[p].empty() && !phase_moved_[p]) continue;
    if (has_band || !crossing[p].empty()) rebuilt = true;
    band = Band();  // an empty band is cheap to copy
    band.phase = p;
    if (crossing[p].empty()) continue;  // no boundary: the phase fills its components or vanished
    std::vector<int> seeds;
    for (const auto& [v, value] : corner_values[p]) seeds.push_back(v);
    build_band(band, seeds);
    ++rebuilds_;
  }
  if (rebuilt) {
    for (int v : band_vertices_) band_slot_[v] = -1;
    index_bands();
  }
  std::fill(phase_moved_.begin(), phase_moved_.end(), 0);
  for (auto& band : bands_) {
    if (band.vertices.empty()) continue;
    const int p = band.phase;
    // Where only a lower phase a's band also reaches, the bands describe the same curve and phi_p = -phi_a (the
    // projection makes it so, and the mirrored rows need it): a's fresh distances are fixed seeds there, and the
    // march covers only the rest (near junctions and single bands), entering the shared part no deeper than its rim.
    frozen_.clear();
    for (size_t i = 0; i < band.vertices.size(); ++i) {
      const int slot = band_slot_[band.vertices[i]];
      const int e = entry_offset_[slot];
      if (entry_offset_[slot + 1] - e == 2 && entry_band_[e + 1] == p) {  // entries are in band (= phase) order
        frozen_.emplace_back(static_cast<int>(i), e);
        shared_[band.vertices[i]] = 1;
      }
    }
    for (const auto& [v, value] : corner_values[p]) phi_scratch_(v) = value;
    for (int v : band.vertices) active_[v] = 1;
    seeds_ = zero_set_seeds(V_, F_, phi_scratch_, &crossing[p]);
    for (const auto& [i, e] : frozen_) {
      const int v = band.vertices[i];
      bool rim = false;
      for (int w : t.vertex_neighbors[v]) rim = rim || !shared_[w];
      if (rim) seeds_.emplace_back(v, std::abs(bands_[entry_band_[e]].phi(entry_local_[e])));
      else active_[v] = 0;
    }
    seeds_.erase(std::remove_if(seeds_.begin(), seeds_.end(), [&](const auto& seed) { return !active_[seed.first]; }),
                 seeds_.end());
    fast_marching(V_, F_, t, seeds_, INFINITY, &active_, distance_scratch_, touched_, fmm_workspace_);
    band.phi.resize(static_cast<Eigen::Index>(band.vertices.size()));
    for (size_t i = 0; i < band.vertices.size(); ++i) {
      const int v = band.vertices[i];
      const double d = std::min(distance_scratch_(v), reach_);
      band.phi(i) = vertex_phases_(v) == p ? -d : d;
    }
    for (const auto& [i, e] : frozen_) {
      band.phi(i) = -bands_[entry_band_[e]].phi(entry_local_[e]);
      shared_[band.vertices[i]] = 0;
    }
    for (int v : touched_) distance_scratch_(v) = INFINITY;
    for (int v : band.vertices) active_[v] = 0;
    for (const auto& [v, value] : corner_values[p]) phi_scratch_(v) = 0;
  }
  initialised_ = true;
}

void LevelSetFlow::build_band(Band& band, const std::vector<int>& seeds) {
  const auto& t = ops_.topology;
  const int rings = options_.band_rings;
  for (int s : seeds)
    if (local_index_[s] < 0) {
      local_index_[s] = static_cast<int>(band.vertices.size());
      band.vertices.push_back(s);
      band.depth.push_back(0);
    }
  // Updated rows (depth <= rings - 2) need the faces around them. Paper mode also evaluates W_grad two rings
  // further (fits may use the 2-ring), at the flux points up to depth `rings`.
  const bool paper = options_.divergence == Divergence::Paper;
  const int outer = paper ? rings + 2 : rings - 1;
  for (size_t head = 0; head < band.vertices.size(); ++head) {
    const int v = band.vertices[head];
    const int d = band.depth[head];
    if (d == outer) continue;
    for (int w : t.vertex_neighbors[v])
      if (local_index_[w] < 0) {
        local_index_[w] = static_cast<int>(band.vertices.size());
        band.vertices.push_back(w);
        band.depth.push_back(d + 1);
      }
  }
  band.gradient_rows = static_cast<int>(std::upper_bound(band.depth.begin(), band.depth.end(), rings) -
                                        band.depth.begin());
  band.updated_rows = static_cast<int>(std::upper_bound(band.depth.begin(), band.depth.end(), rings - 2) -
                                       band.depth.begin());

  if (paper) {
    // The paper's W_grad rows give |grad phi| at the updated vertices and the gradient at the flux points.
    std::vector<Eigen::Triplet<double>> triplets;
    for (int i = 0; i < band.gradient_rows; ++i)
      for (int c = 0; c < 3; ++c)
        for (SparseMatrix::InnerIterator it(ops_.gradient, 3 * band.vertices[i] + c); it; ++it) {
          const int j = local_index_[it.col()];
          if (j < 0) throw std::logic_error("fit support reaches outside the narrow band");
          triplets.emplace_back(3 * i + c, j, it.value());
        }
    band.G.resize(3 * band.gradient_rows, static_cast<Eigen::Index>(band.vertices.size()));
    band.G.setFromTriplets(triplets.begin(), triplets.end());
    triplets.clear();
    // Flux g grad phi / |grad phi| at the gradient rows, then W_div (Eq. 10) at the updated rows.
    for (int i = 0; i < band.updated_rows; ++i)
      for (SparseMatrix::InnerIterator it(ops_.divergence, band.vertices[i]); it; ++it) {
        const int j = local_index_[it.col() / 3];
        if (j < 0 || j >= band.gradient_rows) throw std::logic_error("fit support reaches outside the narrow band");
        triplets.emplace_back(i, 3 * j + it.col() % 3, it.value());
      }
    band.divergence.resize(band.updated_rows, 3 * band.gradient_rows);
    band.divergence.setFromTriplets(triplets.begin(), triplets.end());
    band.flux_g.resize(band.gradient_rows);
    for (int i = 0; i < band.gradient_rows; ++i) band.flux_g(i) = g_(band.vertices[i]);
  } else {
    // Weak (P1 finite element) divergence: (L phi)_i = -1/M_i sum_f A_f w_f grad B_i . grad phi_f over the faces
    // around i, with lumped areas M_i. L = -M^-1 P^T diag(A w) P is negative semi-definite in the M inner product
    // for any weights w >= 0, so the flow cannot grow modes, and mesh boundaries get the natural condition.
    std::vector<int> faces;
    for (int i = 0; i < band.updated_rows; ++i)
      for (int f : t.vertex_faces[band.vertices[i]])
        if (face_index_[f] < 0) {
          face_index_[f] = static_cast<int>(faces.size());
          faces.push_back(f);
        }
    const auto points = static_cast<Eigen::Index>(faces.size());
    band.face_ids = faces;
    band.face_corners.resize(faces.size());
    band.face_stiffness.resize(6 * faces.size());
    band.face_area.resize(points);
    band.flux_g.resize(points);
    for (Eigen::Index k = 0; k < points; ++k) {
      const int f = faces[k];
      Vec3 basis[3];
      band.face_area(k) = hat_gradients(V_, F_, f, basis);
      double* stiffness = &band.face_stiffness[6 * k];
      for (int a = 0, n = 0; a < 3; ++a)
        for (int b = a; b < 3; ++b) stiffness[n++] = band.face_area(k) * basis[a].dot(basis[b]);
      band.flux_g(k) = 0;
      for (int c = 0; c < 3; ++c) {
        band.flux_g(k) += g_(F_(f, c)) / 3;
        band.face_corners[k][c] = local_index_[F_(f, c)];
        if (band.face_corners[k][c] < 0) throw std::logic_error("a face of the narrow band reaches outside it");
      }
    }
    band.inverse_lumped.resize(band.updated_rows);
    band.inverse_mass.resize(band.updated_rows);
    for (int i = 0; i < band.updated_rows; ++i) {
      const int v = band.vertices[i];
      double lumped = 0;
      for (int f : t.vertex_faces[v]) lumped += band.face_area(face_index_[f]) / 3;
      band.inverse_lumped(i) = 1 / lumped;
      // Selective mass scaling: a vertex too stiff for the explicit step gets a larger lumped mass.
      band.inverse_mass(i) = mass_scaling_ ? 1 / (lumped * std::max(1.0, dt_ * row_bound_(v) / kMassScaling)) : 1 / lumped;
    }
    for (int f : faces) face_index_[f] = -1;
    band.evolved.resize(band.updated_rows);
    for (int i = 0; i < band.updated_rows; ++i) band.evolved[i] = i;
    band.active_faces = static_cast<int>(points);
    if (options_.scheme == Scheme::SemiImplicit) assemble_weak_operators(band, band.flux, band.divergence);
  }
  for (int v : band.vertices) local_index_[v] = -1;
}

// The weak form's operators over the band's evolved rows and active faces, as sparse matrices: flux = the P1
// face gradients (3 rows per face, x y z), divergence = -M^-1 P^T diag(area) (one row per evolved row).
void LevelSetFlow::assemble_weak_operators(const Band& band, SparseMatrix& flux, SparseMatrix& divergence) const {
  std::vector<Eigen::Triplet<double>> flux_entries, divergence_entries;
  std::vector<int> row_of(band.vertices.size(), -1);
  for (size_t r = 0; r < band.evolved.size(); ++r) row_of[band.evolved[r]] = static_cast<int>(r);
  for (int k = 0; k < band.active_faces; ++k) {
    Vec3 basis[3];
    hat_gradients(V_, F_, band.face_ids[k], basis);
    for (int c = 0; c < 3; ++c) {
      const int j = band.face_corners[k][c];
      for (int x = 0; x < 3; ++x) {
        const double value = basis[c](x);
        flux_entries.emplace_back(3 * k + x, j, value);
        if (row_of[j] >= 0) divergence_entries.emplace_back(row_of[j], 3 * k + x, -band.face_area(k) * value * band.inverse_mass(j));
      }
    }
  }
  flux.resize(3 * band.active_faces, static_cast<Eigen::Index>(band.vertices.size()));
  flux.setFromTriplets(flux_entries.begin(), flux_entries.end());
  divergence.resize(static_cast<Eigen::Index>(band.evolved.size()), 3 * band.active_faces);
  divergence.setFromTriplets(divergence_entries.begin(), divergence_entries.end());
}

void LevelSetFlow::index_bands() {
  band_vertices_.clear();
  for (const auto& band : bands_)
    for (int v : band.vertices)
      if (local_index_[v] < 0) {  // marked once, sorted once: half the entries of sorting all
        local_index_[v] = 0;
        band_vertices_.push_back(v);
      }
  std::sort(band_vertices_.begin(), band_vertices_.end());
  for (size_t i = 0; i < band_vertices_.size(); ++i) local_index_[band_vertices_[i]] = static_cast<int>(i);
  entry_offset_.assign(band_vertices_.size() + 1, 0);
  for (const auto& band : bands_)
    for (int v : band.vertices) ++entry_offset_[local_index_[v] + 1];
  for (size_t i = 0; i < band_vertices_.size(); ++i) entry_offset_[i + 1] += entry_offset_[i];
  entry_band_.resize(entry_offset_.back());
  entry_local_.resize(entry_offset_.back());
  std::vector<int> fill(entry_offset_.begin(), entry_offset_.end() - 1);
  for (size_t b = 0; b < bands_.size(); ++b)
    for (size_t i = 0; i < bands_[b].vertices.size(); ++i) {
      const int e = fill[local_index_[bands_[b].vertices[i]]]++;
      entry_band_[e] = static_cast<int>(b);
      entry_local_[e] = static_cast<int>(i);
    }
  for (size_t i = 0; i < band_vertices_.size(); ++i) {
    band_slot_[band_vertices_[i]] = static_cast<int>(i);
    local_index_[band_vertices_[i]] = -1;
  }
  share_interfaces();
}

void LevelSetFlow::share_interfaces() {
  // The area terms' normal speed: the balloon nu g (Section 7.1) and the fidelity lambda g, which pushes each front
  // back toward the input's boundary (grows the phase where the input had it, shrinks it elsewhere).
  const bool fidelity = constraints_.fidelity.size() != 0;
  auto rate = [&](int phase, int v) {
    double r = balloon_phase_[phase] ? options_.balloon * g_(v) : 0.0;
    if (fidelity) {
      const double f = constraints_.fidelity(v) * g_(v);
      r += constraints_.reference_phases(v) == phase ? f : -f;
    }
    return r;
  };
  for (auto& band : bands_) {
    band.mirrored.clear();
    band.balloon_rate.resize(band.updated_rows);
    for (int i = 0; i < band.updated_rows; ++i) band.balloon_rate(i) = rate(band.phase, band.vertices[i]);
  }
  if (options_.scheme != Scheme::Explicit || options_.divergence != Divergence::Weak) return;
  mirrored_slot_.assign(band_vertices_.size(), 0);
  // A row of band b is mirrored from band a < b when a and b are the only bands at its vertex and at all of its
  // neighbours (the faces its step reads), and both evolve it. The projection then leaves phi_b = -phi_a there,
  // and the flow is odd in phi, so a's step is b's step negated. The balloon term is even: the projection of the
  // two steps would give a's row nu_a - (nu_a + nu_b) / 2, which a now takes alone.
  if (options_.evolve_interfaces_once) {
    const auto& neighbours = ops_.topology.vertex_neighbors;
    auto pair_at = [&](int slot, int& a, int& b) {
      if (slot < 0 || entry_offset_[slot + 1] - entry_offset_[slot] != 2) return false;
      a = entry_band_[entry_offset_[slot]];  // entries are in band order
      b = entry_band_[entry_offset_[slot] + 1];
      return true;
    };
    for (size_t slot = 0; slot < band_vertices_.size(); ++slot) {
      int a, b;
      if (!pair_at(static_cast<int>(slot), a, b)) continue;
      const int ia = entry_local_[entry_offset_[slot]], ib = entry_local_[entry_offset_[slot] + 1];
      if (ia >= bands_[a].updated_rows || ib >= bands_[b].updated_rows) continue;
      const int v = band_vertices_[slot];
      bool shared = true;
      for (int w : neighbours[v]) {
        int wa, wb;
        shared = shared && pair_at(band_slot_[w], wa, wb) && wa == a && wb == b;
      }
      if (!shared) continue;
      bands_[b].mirrored.push_back({ib, a, ia});
      mirrored_slot_[slot] = 1;
      bands_[a].balloon_rate(ia) = 0.5 * (rate(a, v) - rate(b, v));
    }
  }
  // A vertex outside every tube, with no unconfined phase at it, is held: its phi is not stepped, so a front
  // reaching the tube's edge settles against it (reinitialisation keeps it a distance) instead of pressing on it
  // every step.
  auto held = [&](int v) {
    if (constraints_.free_vertices.empty() || constraints_.free_vertices[v]) return false;
    const int slot = band_slot_[v];
    if (slot >= 0 && constraints_.unconfined_phase >= 0)
      for (int e = entry_offset_[slot]; e < entry_offset_[slot + 1]; ++e)
        if (bands_[entry_band_[e]].phase == constraints_.unconfined_phase) return false;
    return true;
  };
  // Evolved rows, and the faces around them first so that the step reads a prefix of the face arrays.
  std::vector<char> evolved, active;
  std::vector<int> order;
  for (auto& band : bands_) {
    evolved.assign(band.vertices.size(), 0);
    for (int i = 0; i < band.updated_rows; ++i) evolved[i] = !held(band.vertices[i]);
    for (const auto& m : band.mirrored) evolved[m.row] = 0;
    band.evolved.clear();
    for (int i = 0; i < band.updated_rows; ++i)
      if (evolved[i]) band.evolved.push_back(i);
    const auto faces = static_cast<int>(band.face_corners.size());
    active.resize(faces);
    band.active_faces = 0;
    for (int k = 0; k < faces; ++k) {
      const auto& c = band.face_corners[k];
      active[k] = evolved[c[0]] || evolved[c[1]] || evolved[c[2]];
      band.active_faces += active[k];
    }
    // Usually the faces are in order already (the band and its neighbours' bands did not change).
    if (std::is_partitioned(active.begin(), active.end(), [](char a) { return a != 0; })) continue;
    order.clear();
    for (int pass = 0; pass < 2; ++pass)
      for (int k = 0; k < faces; ++k)
        if ((active[k] != 0) == (pass == 0)) order.push_back(k);
    const auto ids = band.face_ids;
    const auto corners = band.face_corners;
    const auto stiffness = band.face_stiffness;
    const Vector area = band.face_area, g = band.flux_g;
    for (int k = 0; k < faces; ++k) {
      band.face_ids[k] = ids[order[k]];
      band.face_corners[k] = corners[order[k]];
      std::copy_n(&stiffness[6 * order[k]], 6, &band.face_stiffness[6 * k]);
      band.face_area(k) = area(order[k]);
      band.flux_g(k) = g(order[k]);
    }
  }
}

void LevelSetFlow::evolve(Band& band) {
  if (advance(band, dt_)) {
    if (options_.scheme == Scheme::SemiImplicit) band.phi.head(band.updated_rows) = band.work.update;
    return;
  }
  // A semi-implicit solve that stalls (stiff rows, e.g. near the mesh boundary) is retried as 2, 4, 8 substeps.
  const Vector start = band.phi;
  for (int substeps = 2; substeps <= 8; substeps *= 2) {
    bool ok = true;
    for (int k = 0; k < substeps && ok; ++k) {
      ok = advance(band, dt_ / substeps);
      if (ok) band.phi.head(band.updated_rows) = band.work.update;
    }
    ++solver_retries_;
    const Vector result = band.work.update;  // rare path (a stalled solve): allocation does not matter
    band.phi = start;
    if (ok) {
      band.phi.head(band.updated_rows) = result;
      return;
    }
  }
  throw std::runtime_error("semi-implicit step: the linear solver did not converge even with 8 substeps; try the explicit "
                           "scheme");
}

// |grad phi| at each updated row i: the area-weighted mean of the face gradients' Q around it (first order, like
// the P1 flux). A harmonic mean (the lumped mass of Walkington's scheme) is smaller wherever a face straddles a
// ridge of phi and delays pinch-offs (a thin bar then splits too late).
void LevelSetFlow::vertex_norms(const Band& band, const Vector& face_q, Vector& accumulator, Vector& norm) const {
  accumulator.setZero(static_cast<Eigen::Index>(band.vertices.size()));
  for (int k = 0; k < band.active_faces; ++k)
    for (int j : band.face_corners[k]) accumulator(j) += band.face_area(k) / 3 * face_q(k);
  norm = accumulator.head(band.updated_rows).cwiseProduct(band.inverse_lumped);
}

// Eq. 4 of the explicit weak scheme in place, over the faces. With K_f = A_f (grad B_i . grad B_j) the face's P1
// stiffness, corner i's share of the weak divergence is w_f (K_f phi)_i and |grad phi_f|^2 = phi . K_f phi / A_f, so
// one pass gives K_f phi and |grad phi_f|^2, whole-array passes give Q_f and w_f = g_f / Q_f (a square root and a
// division per face vectorise that way), one pass scatters w_f K_f phi and the |grad phi| means to the corners, one
// updates the evolved rows.
void LevelSetFlow::explicit_weak_step(Band& band) {
  Band::Work& w = band.work;
  const int faces = band.active_faces;
  const double* phi = band.phi.data();
  w.grad.resize(3 * faces);
  w.face_q.resize(faces);
  for (int k = 0; k < faces; ++k) {
    const auto& c = band.face_corners[k];
    const double* K = &band.face_stiffness[6 * k];
    const double p0 = phi[c[0]], p1 = phi[c[1]], p2 = phi[c[2]];
    const double s0 = K[0] * p0 + K[1] * p1 + K[2] * p2;
    const double s1 = K[1] * p0 + K[3] * p1 + K[4] * p2;
    const double s2 = K[2] * p0 + K[4] * p1 + K[5] * p2;
    w.grad(3 * k) = s0;
    w.grad(3 * k + 1) = s1;
    w.grad(3 * k + 2) = s2;
    w.face_q(k) = p0 * s0 + p1 * s1 + p2 * s2;
  }
  // phi . K_f phi cancels where phi is nearly constant on the face (K_f's rows sum to zero): its rounding error,
  // about 1e-16 (phi / h)^2, can make it slightly negative; in single precision it exceeded epsilon^2 (NaNs).
  w.face_q = ((w.face_q.array() / band.face_area.head(faces).array()).max(0.0) + options_.epsilon * options_.epsilon).sqrt();
  w.point_weight = band.flux_g.head(faces).cwiseQuotient(w.face_q);
  const auto size = static_cast<Eigen::Index>(band.vertices.size());
  w.div.setZero(size);
  w.norm.setZero(size);
  for (int k = 0; k < faces; ++k) {
    const auto& c = band.face_corners[k];
    const double weight = w.point_weight(k), q = band.face_area(k) / 3 * w.face_q(k);
    for (int j = 0; j < 3; ++j) {
      w.div(c[j]) += weight * w.grad(3 * k + j);
      w.norm(c[j]) += q;  // vertex_norms' mean, fused into this pass
    }
  }
  for (int i : band.evolved)
    // The mass scaling slows the area terms with the curvature term, so it changes no stationary state.
    band.phi(i) += dt_ * w.norm(i) * band.inverse_lumped(i) * band.inverse_mass(i) *
                   (-w.div(i) - band.balloon_rate(i) / band.inverse_lumped(i));
}

// Eq. 4 (+ the balloon of Section 7.1): phi_t = |grad phi| div(g grad phi / |grad phi|) - nu g |grad phi|, one step
// of length dt for the paper's divergence and the semi-implicit scheme: explicit in place in band.phi,
// semi-implicit into band.work.update. False when the semi-implicit solve did not converge.
bool LevelSetFlow::advance(Band& band, double dt) {
  const bool paper = options_.divergence == Divergence::Paper;
  const SparseMatrix& flux_op = paper ? band.G : band.flux;
  const int updated = band.updated_rows;
  const auto points = band.flux_g.size();
  const double eps2 = options_.epsilon * options_.epsilon;
  // Buffers live with the band: no allocation per step (Blender's jemalloc made per-step temporaries 8x slower).
  Band::Work& w = band.work;
  // Data flow: phi -> gradient at the flux points -> Q = |grad phi| there -> divergence of g grad phi / Q, times
  // |grad phi| at the updated vertices (Eq. 4).
  const bool explicit_step = options_.scheme == Scheme::Explicit;
  w.grad.noalias() = flux_op * band.phi;
  // Q and g / Q at every flux point, as whole-array passes: one square root and one division per point, which
  // stall the pipeline when taken one point at a time, vectorise this way.
  using Points = Eigen::Map<Eigen::Matrix<double, 3, Eigen::Dynamic>>;
  Points grad(w.grad.data(), 3, points);
  w.face_q = (grad.colwise().squaredNorm().transpose().array() + eps2).sqrt();
  w.point_weight = band.flux_g.cwiseQuotient(w.face_q);
  if (explicit_step) {
    grad.array().rowwise() *= w.point_weight.transpose().array();
  } else {
    w.weight.resize(3 * points);
    Points(w.weight.data(), 3, points).rowwise() = w.point_weight.transpose();
  }
  if (paper) w.norm = w.face_q.head(updated);
  else vertex_norms(band, w.face_q, w.div, w.norm);
  if (explicit_step) {
    // In place: row i reads only its own old value.
    w.div.noalias() = band.divergence * w.grad;
    for (int i = 0; i < updated; ++i) band.phi(i) += dt * w.norm(i) * (w.div(i) - band.balloon_rate(i));
    return true;
  }
  w.update.resize(updated);
  // Linearised around phi^n: A = diag(norm) div diag(g / |grad|) grad, values beyond the updated rows held fixed,
  // so (I - dt A_uu) phi_u = phi_u^n + dt A_uf phi_f - dt nu g norm. Applied matrix-free.
  w.full = band.phi;  // values the solve holds fixed live in its tail
  auto apply_A = [&](const Vector& x_full, Vector& y) {
    w.grad.noalias() = flux_op * x_full;
    w.grad.array() *= w.weight.array();
    y.noalias() = band.divergence * w.grad;
    y.array() *= w.norm.array();
  };
  w.full.head(updated).setZero();
  apply_A(w.full, w.rhs);
  w.rhs *= dt;
  for (int i = 0; i < updated; ++i) w.rhs(i) += band.phi(i) - dt * band.balloon_rate(i) * w.norm(i);
  w.full.tail(w.full.size() - updated).setZero();
  auto apply_M = [&](const Vector& x, Vector& y) {
    w.full.head(updated) = x;
    apply_A(w.full, y);
    y = x - dt * y;
  };
  // diag(A)_ii = norm_i sum_k div(i, k) weight_k grad(k, i); rows are sorted, so grad(k, i) is a binary search.
  w.inverse_diagonal.resize(updated);
  for (int i = 0; i < updated; ++i) {
    double a = 0;
    for (SparseMatrix::InnerIterator it(band.divergence, i); it; ++it) {
      const int k = static_cast<int>(it.col());
      const int* begin = flux_op.innerIndexPtr() + flux_op.outerIndexPtr()[k];
      const int* end = flux_op.innerIndexPtr() + flux_op.outerIndexPtr()[k + 1];
      const int* found = std::lower_bound(begin, end, i);
      if (found != end && *found == i) a += it.value() * w.weight(k) * flux_op.valuePtr()[found - flux_op.innerIndexPtr()];
    }
    w.inverse_diagonal(i) = 1 / (1 - dt * w.norm(i) * a);
  }
  w.update = band.phi.head(updated);
  SolveReport solve;
  if (paper) {
    solve = bicgstab(apply_M, w.inverse_diagonal, w.rhs, w.update, 1e-6, 300, w.solver);
  } else {
    // Rows scaled by S = M / norm: S (I - dt A_uu) = S + dt P_u^T diag(area g / Q) P_u, symmetric positive definite.
    w.scale = band.inverse_lumped.cwiseProduct(w.norm).cwiseInverse();
    w.rhs.array() *= w.scale.array();
    w.inverse_diagonal.array() /= w.scale.array();
    auto apply_scaled = [&](const Vector& x, Vector& y) {
      apply_M(x, y);
      y.array() *= w.scale.array();
    };
    solve = conjugate_gradient(apply_scaled, w.inverse_diagonal, w.rhs, w.update, 1e-6, 300, w.solver);
  }
  last_solver_iterations_ = std::max(last_solver_iterations_, solve.iterations);
  return solve.converged && w.update.allFinite();
}

void LevelSetFlow::throw_diverged() const {
  // An explicit step above the mesh's stability limit makes phi grow without bound (then NaN); a caller's
  // time_step gets no mass scaling, so that is the caller's option to change.
  std::ostringstream message;
  message << std::setprecision(3) << "the flow diverged: ";
  if (options_.divergence == Divergence::Paper)
    message << "the paper's W_div is unstable on this mesh (divergence 'weak' is not)";
  else if (options_.time_step > 0)
    message << "time_step " << options_.time_step << " is too large for this mesh (0 = the automatic step)";
  else
    throw std::runtime_error("the level-set flow diverged at its automatic step (phi not finite)");
  throw std::invalid_argument(message.str());
}

bool LevelSetFlow::bounded() const {
  // Between reinitialisations phi stays within a few band reaches of its signed distances; a thousand reaches, or
  // not finite, is an unstable step growing without bound.
  for (const auto& band : bands_)
    if (band.phi.size() > 0 && !(band.phi.cwiseAbs().maxCoeff() <= 1000 * reach_)) return false;
  return true;
}

void LevelSetFlow::project() {
  const int rings = options_.band_rings;
  const auto& neighbours = ops_.topology.vertex_neighbors;
  changed_.clear();
  for (size_t i = 0; i < band_vertices_.size(); ++i) {
    const int begin = entry_offset_[i], end = entry_offset_[i + 1];
    if (end - begin < 2) continue;
    if (!mirrored_slot_.empty() && mirrored_slot_[i]) {
      // phi_b = -phi_a exactly: the shift is 0, and only a change of sign changes the phase.
      const Band& a = bands_[entry_band_[begin]];
      const double value = a.phi(entry_local_[begin]);
      const int phase = vertex_phases_(band_vertices_[i]);
      if (phase == a.phase ? value < 0 : (phase == bands_[entry_band_[begin + 1]].phase && value > 0)) continue;
    }
    double m1 = INFINITY, m2 = INFINITY;
    int best = -1;
    for (int e = begin; e < end; ++e) {
      const double value = bands_[entry_band_[e]].phi(entry_local_[e]);
      if (value < m1) {
        m2 = m1;
        m1 = value;
        best = e;
      } else if (value < m2) {
        m2 = value;
      }
    }
    if (best < 0) throw_diverged();
    const double shift = 0.5 * (m1 + m2);
    for (int e = begin; e < end; ++e) bands_[entry_band_[e]].phi(entry_local_[e]) -= shift;
    const int v = band_vertices_[i];
    const int phase = bands_[entry_band_[best]].phase;
    if (phase == vertex_phases_(v)) continue;
    // No nucleation: a phase advances across edges only. The linearised scheme is not monotone and can overshoot
    // near the ridges of the distance functions, which would otherwise seed specks of a phase far from its front.
    // With keep_segments a phase also keeps its last vertex.
    bool reached = false;
    for (int w : neighbours[v]) reached |= vertex_phases_(w) == phase;
    const int old_phase = vertex_phases_(v);
    if (options_.keep_segments && phase_size_[old_phase] == 1) reached = false;
    // Outside every tube a vertex keeps its phase (the hard constraint of the refinement energy).
    if (!constraints_.free_vertices.empty() && !constraints_.free_vertices[v] &&
        old_phase != constraints_.unconfined_phase && phase != constraints_.unconfined_phase)
      reached = false;
    if (!reached) {
      // Keep the old phase: swap the two smallest values so it stays the only negative one.
      for (int e = begin; e < end; ++e) {
        double& value = bands_[entry_band_[e]].phi(entry_local_[e]);
        if (e == best) value = 0.5 * (m2 - m1);
        else if (bands_[entry_band_[e]].phase == vertex_phases_(v)) value = -0.5 * (m2 - m1);
      }
      continue;
    }
    changed_.emplace_back(v, phase);
    --phase_size_[old_phase];
    ++phase_size_[phase];
    // Only the two fronts involved moved: the bands of other phases holding v are unaffected.
    for (int e = begin; e < end; ++e) {
      const int band_phase = bands_[entry_band_[e]].phase;
      if (band_phase != phase && band_phase != old_phase) continue;
      const int depth = bands_[entry_band_[e]].depth[entry_local_[e]];
      if (depth >= 2) phase_moved_[band_phase] = 1;
      if (depth >= rings - 2) band_exhausted_ = true;
    }
  }
  // Committed after the sweep, so "reached" looks at the phases before this step.
  for (const auto& [v, phase] : changed_) vertex_phases_(v) = phase;
}

void LevelSetFlow::step() {
  const bool fused = options_.scheme == Scheme::Explicit && options_.divergence == Divergence::Weak;
  for (auto& band : bands_) {
    if (band.updated_rows == 0) continue;
    if (!fused) evolve(band);
    else if (!band.evolved.empty()) explicit_weak_step(band);
  }
  for (auto& band : bands_)
    for (const auto& m : band.mirrored) band.phi(m.row) = -bands_[m.band].phi(m.local);
  project();
}

double LevelSetFlow::bare_product_seconds(int repeats) const {
  // The explicit weak step works on the faces directly: its yardstick is the same operators as sparse matrices,
  // assembled here outside the timing.
  std::vector<const SparseMatrix*> flux(bands_.size()), divergence(bands_.size());
  std::vector<SparseMatrix> assembled(2 * bands_.size());
  for (size_t b = 0; b < bands_.size(); ++b) {
    const Band& band = bands_[b];
    if (options_.divergence == Divergence::Paper) {
      flux[b] = &band.G;
      divergence[b] = &band.divergence;
    } else if (options_.scheme == Scheme::SemiImplicit) {
      flux[b] = &band.flux;
      divergence[b] = &band.divergence;
    } else {
      assemble_weak_operators(band, assembled[2 * b], assembled[2 * b + 1]);
      flux[b] = &assembled[2 * b];
      divergence[b] = &assembled[2 * b + 1];
    }
  }
  // A mean, like the steps it is compared with, so that a loaded machine's cache misses weigh on both alike; after
  // one untimed pass, as the steps run with the bands in cache.
  double sink = 0;
  double start = 0;
  for (int r = -1; r < repeats; ++r) {
    if (r == 0) start = thread_seconds();
    for (size_t b = 0; b < bands_.size(); ++b) {
      if (divergence[b]->rows() == 0) continue;
      bands_[b].work.grad.noalias() = *flux[b] * bands_[b].phi;
      bands_[b].work.div.noalias() = *divergence[b] * bands_[b].work.grad;
      sink += bands_[b].work.div(0);
    }
  }
  const double seconds = (thread_seconds() - start) / std::max(1, repeats);
  return sink == INFINITY ? 0 : seconds;  // sink keeps the products from being optimised away
}

}  // namespace segrefine
