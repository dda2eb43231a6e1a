#include "segrefine/level_set_flow.h"

#include "segrefine/bicgstab.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

namespace segrefine {

LevelSetFlow::LevelSetFlow(const Vertices& V, const Faces& F, const DifferentialOperators& ops, const Vector& g,
                           const IntVector& vertex_phases, int num_phases, const FlowOptions& options,
                           std::vector<char> balloon_phase)
    : V_(V),
      F_(F),
      ops_(ops),
      g_(g),
      options_(options),
      num_phases_(num_phases),
      balloon_phase_(std::move(balloon_phase)),
      vertex_phases_(vertex_phases) {
  const int n = ops.topology.num_vertices;
  if (options.band_rings < 3) throw std::invalid_argument("band_rings must be at least 3");
  if (options.reinit_interval < 1) throw std::invalid_argument("reinit_interval must be at least 1");
  if (!(options.time_step >= 0) || !std::isfinite(options.time_step))
    throw std::invalid_argument("time_step must be finite and non-negative (0 = automatic)");
  if (!std::isfinite(options.balloon)) throw std::invalid_argument("balloon must be finite");
  if (!(options.epsilon > 0)) throw std::invalid_argument("epsilon must be positive");
  if (g.size() != n) throw std::invalid_argument("indicator g must have one value per vertex");
  if (balloon_phase_.empty()) balloon_phase_.assign(num_phases, 1);

  std::vector<double> lengths(ops.topology.edges.rows());
  double max_edge = 0;
  for (Eigen::Index e = 0; e < ops.topology.edges.rows(); ++e) {
    lengths[e] = (V.row(ops.topology.edges(e, 0)) - V.row(ops.topology.edges(e, 1))).norm();
    mean_edge_ += lengths[e];
    max_edge = std::max(max_edge, lengths[e]);
  }
  mean_edge_ /= static_cast<double>(lengths.size());
  const size_t tenth = lengths.size() / 10;
  std::nth_element(lengths.begin(), lengths.begin() + tenth, lengths.end());
  small_edge_ = lengths[tenth];
  reach_ = (options.band_rings + 3) * max_edge;

  local_index_.assign(n, -1);
  active_.assign(n, 0);
  band_slot_.assign(n, -1);
  phi_scratch_ = Vector::Zero(n);
  distance_scratch_ = Vector::Constant(n, INFINITY);
  reinitialise();
  dt_ = options.time_step > 0 ? options.time_step : automatic_time_step();
}

double LevelSetFlow::automatic_time_step() const {
  if (options_.scheme == Scheme::SemiImplicit) return options_.semi_implicit_scale * mean_edge_ * mean_edge_;
  // The paper's rule needs the total curve length: about one mean edge per crossed face, each face counted by the
  // two phases it separates.
  double crossed = 0;
  for (const auto& band : bands_)
    for (size_t i = 0; i < band.vertices.size() && band.depth[i] == 0; ++i) crossed += 1;
  const double length = 0.5 * crossed * mean_edge_;
  return std::min(length * length / 100, options_.explicit_stability * small_edge_ * small_edge_);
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

  for (int v : band_vertices_) band_slot_[v] = -1;
  bands_.clear();
  for (int p = 0; p < num_phases_; ++p) {
    if (crossing[p].empty()) continue;  // the phase fills its components or has vanished: nothing to evolve
    Band band;
    band.phase = p;
    std::vector<int> seeds;
    for (const auto& [v, value] : corner_values[p]) seeds.push_back(v);
    build_band(band, seeds);
    for (const auto& [v, value] : corner_values[p]) phi_scratch_(v) = value;
    for (int v : band.vertices) active_[v] = 1;
    distance_to_zero_set(V_, F_, t, phi_scratch_, &crossing[p], INFINITY, &active_, distance_scratch_, touched_,
                         fmm_workspace_);
    band.phi.resize(static_cast<Eigen::Index>(band.vertices.size()));
    for (size_t i = 0; i < band.vertices.size(); ++i) {
      const int v = band.vertices[i];
      const double d = std::min(distance_scratch_(v), reach_);
      band.phi(i) = vertex_phases_(v) == p ? -d : d;
    }
    for (int v : touched_) distance_scratch_(v) = INFINITY;
    for (int v : band.vertices) active_[v] = 0;
    for (const auto& [v, value] : corner_values[p]) phi_scratch_(v) = 0;
    band.phi_at_reinitialise = band.phi;
    bands_.push_back(std::move(band));
  }
  index_bands();
  initialised_ = true;
  band_exhausted_ = false;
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
  // Gradient rows (depth <= rings) need values two rings out (fits may use the 2-ring); updated rows (depth <=
  // rings - 2) need gradients two rings out.
  for (size_t head = 0; head < band.vertices.size(); ++head) {
    const int v = band.vertices[head];
    const int d = band.depth[head];
    if (d == rings + 2) continue;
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
  for (int i = 0; i < band.updated_rows; ++i)
    for (SparseMatrix::InnerIterator it(ops_.divergence, band.vertices[i]); it; ++it) {
      const int j = local_index_[it.col() / 3];
      if (j < 0 || j >= band.gradient_rows) throw std::logic_error("fit support reaches outside the narrow band");
      triplets.emplace_back(i, 3 * j + it.col() % 3, it.value());
    }
  band.D.resize(band.updated_rows, 3 * band.gradient_rows);
  band.D.setFromTriplets(triplets.begin(), triplets.end());
  for (int v : band.vertices) local_index_[v] = -1;
}

void LevelSetFlow::index_bands() {
  band_vertices_.clear();
  for (const auto& band : bands_) band_vertices_.insert(band_vertices_.end(), band.vertices.begin(), band.vertices.end());
  std::sort(band_vertices_.begin(), band_vertices_.end());
  band_vertices_.erase(std::unique(band_vertices_.begin(), band_vertices_.end()), band_vertices_.end());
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
}

// Eq. 4 (+ the balloon of Section 7.1): phi_t = |grad phi| div(g grad phi / |grad phi|) - nu g |grad phi|.
void LevelSetFlow::evolve(Band& band) {
  const int rows = band.gradient_rows, updated = band.updated_rows;
  const double eps2 = options_.epsilon * options_.epsilon;
  const double nu = balloon_phase_[band.phase] ? options_.balloon : 0.0;
  // Data flow: phi -> grad (3 x rows) -> norm, weight = g / norm -> [explicit] div of weighted field -> update.
  const Vector grad = band.G * band.phi;
  Vector norm(rows), weight(3 * rows);
  for (int i = 0; i < rows; ++i) {
    norm(i) = std::sqrt(grad.segment<3>(3 * i).squaredNorm() + eps2);
    weight.segment<3>(3 * i).setConstant(g_(band.vertices[i]) / norm(i));
  }
  update_.resize(updated);
  if (options_.scheme == Scheme::Explicit) {
    const Vector div = band.D * weight.cwiseProduct(grad);
    for (int i = 0; i < updated; ++i)
      update_(i) = band.phi(i) + dt_ * norm(i) * (div(i) - nu * g_(band.vertices[i]));
  } else {
    // Linearised around phi^n: A = diag(norm) D diag(g / norm) G, values beyond the updated rows held fixed, so
    // (I - dt A_uu) phi_u = phi_u^n + dt A_uf phi_f - dt nu g norm. Applied matrix-free.
    Vector full = band.phi;
    auto apply_A = [&](const Vector& x_full, Vector& y) {
      y = norm.head(updated).cwiseProduct(band.D * weight.cwiseProduct(band.G * x_full));
    };
    full.head(updated).setZero();
    Vector rhs;
    apply_A(full, rhs);
    rhs *= dt_;
    for (int i = 0; i < updated; ++i) rhs(i) += band.phi(i) - dt_ * nu * g_(band.vertices[i]) * norm(i);
    full.tail(full.size() - updated).setZero();
    auto apply_M = [&](const Vector& x, Vector& y) {
      full.head(updated) = x;
      apply_A(full, y);
      y = x - dt_ * y;
    };
    // diag(A)_ii = norm_i sum_k D(i, k) weight_k G(k, i): G's rows are sorted, so each G(k, i) is a binary search.
    Vector inverse_diagonal(updated);
    for (int i = 0; i < updated; ++i) {
      double a = 0;
      for (SparseMatrix::InnerIterator it(band.D, i); it; ++it) {
        const int k = static_cast<int>(it.col());
        const int* begin = band.G.innerIndexPtr() + band.G.outerIndexPtr()[k];
        const int* end = band.G.innerIndexPtr() + band.G.outerIndexPtr()[k + 1];
        const int* found = std::lower_bound(begin, end, i);
        if (found != end && *found == i) a += it.value() * weight(k) * band.G.valuePtr()[found - band.G.innerIndexPtr()];
      }
      inverse_diagonal(i) = 1 / (1 - dt_ * norm(i) * a);
    }
    update_ = band.phi.head(updated);
    const SolveReport solve = bicgstab(apply_M, inverse_diagonal, rhs, update_, 1e-8, 300);
    last_solver_iterations_ = std::max(last_solver_iterations_, solve.iterations);
    if (!solve.converged || !update_.allFinite())
      throw std::runtime_error("semi-implicit step: BiCGSTAB did not converge (relative residual " +
                               std::to_string(solve.relative_residual) + "); try the explicit scheme");
  }
}

void LevelSetFlow::project() {
  const int rings = options_.band_rings;
  for (size_t i = 0; i < band_vertices_.size(); ++i) {
    const int begin = entry_offset_[i], end = entry_offset_[i + 1];
    if (end - begin < 2) continue;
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
    const double shift = 0.5 * (m1 + m2);
    for (int e = begin; e < end; ++e) bands_[entry_band_[e]].phi(entry_local_[e]) -= shift;
    const int v = band_vertices_[i];
    const int phase = bands_[entry_band_[best]].phase;
    if (phase != vertex_phases_(v)) {
      vertex_phases_(v) = phase;
      for (int e = begin; e < end; ++e)
        if (bands_[entry_band_[e]].depth[entry_local_[e]] >= rings - 3) band_exhausted_ = true;
    }
  }
}

double LevelSetFlow::step() {
  double motion = 0;
  for (auto& band : bands_) {
    evolve(band);
    for (int i = 0; i < band.updated_rows; ++i)
      if (std::abs(band.phi(i)) < mean_edge_) motion = std::max(motion, std::abs(update_(i) - band.phi(i)));
    band.phi.head(band.updated_rows) = update_;
  }
  project();
  return motion;
}

double LevelSetFlow::motion_since_reinitialise() const {
  double motion = 0;
  for (const auto& band : bands_)
    for (int i = 0; i < band.updated_rows; ++i)
      if (std::min(std::abs(band.phi(i)), std::abs(band.phi_at_reinitialise(i))) < mean_edge_)
        motion = std::max(motion, std::abs(band.phi(i) - band.phi_at_reinitialise(i)));
  return motion;
}

}  // namespace segrefine

namespace segrefine {

double LevelSetFlow::bare_product_seconds(int repeats) const {
  double best = INFINITY;
  double sink = 0;
  for (int r = 0; r < repeats; ++r) {
    const auto start = std::chrono::steady_clock::now();
    for (const auto& band : bands_) {
      const Vector grad = band.G * band.phi;
      const Vector div = band.D * grad;
      sink += div.size() ? div(0) : 0.0;
    }
    best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  }
  return sink == INFINITY ? 0 : best;  // sink keeps the products from being optimised away
}

}  // namespace segrefine
