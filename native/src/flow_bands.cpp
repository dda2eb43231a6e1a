// The bands of LevelSetFlow, the same for every scheme: building them around the boundaries, reinitialising phi to
// signed distances on them, sharing two-phase interfaces, and the projection after each step.
#include <algorithm>
#include <cmath>

#include "flow_scheme.h"
#include "segrefine/boundary_search.h"
#include "segrefine/labels.h"
#include "segrefine/level_set_flow.h"
#include "segrefine/zero_level_set.h"

namespace segrefine {

void LevelSetFlow::reinitialise() {
  std::vector<std::vector<int>> crossing(num_phases_);
  crossing_faces(crossing);
  const auto corners = corner_values(crossing);
  band_exhausted_ = false;
  if (rebuild_moved_bands(crossing, corners)) {
    for (int v : band_vertices_) band_slot_[v] = -1;
    index_bands();
  }
  std::fill(phase_moved_.begin(), phase_moved_.end(), 0);
  for (auto& band : bands_)
    if (!band.vertices.empty()) redistance(band, crossing[band.phase], corners[band.phase]);
  initialised_ = true;
}

// Faces where phases meet, per phase, sorted. The curves moved less than a band since the last rebuild, so only
// band faces can be crossed; the first build looks at every face.
void LevelSetFlow::crossing_faces(std::vector<std::vector<int>>& crossing) const {
  const auto& t = ops_.topology;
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
  for (auto& faces : crossing) std::sort(faces.begin(), faces.end());
}

// Values of each phase at the corners of its crossed faces, read before the bands are replaced. Signs follow the
// phases (after a projection they agree; ties at exactly zero are nudged to the vertex's side).
std::vector<std::vector<std::pair<int, double>>> LevelSetFlow::corner_values(
    const std::vector<std::vector<int>>& crossing) const {
  std::vector<std::vector<std::pair<int, double>>> values(num_phases_);
  for (int p = 0; p < num_phases_; ++p)
    for (int f : crossing[p])
      for (int k = 0; k < 3; ++k) {
        const int v = F_(f, k);
        const bool inside = vertex_phases_(v) == p;
        double value = initialised_ ? phi(v, p) : (inside ? -1.0 : 1.0) * 0.5 * mean_edge_;
        const double tiny = 1e-12 * mean_edge_;
        value = inside ? std::min(value, -tiny) : std::max(value, tiny);
        values[p].emplace_back(v, value);
      }
  return values;
}

// Rebuilds a phase's band (and its operators) only when its front has moved two rings or more from where the band
// was centred; the others keep theirs and only get new distances. Phases that gained or lost their boundary gain
// or lose their band. True when some band changed. Bands stay in place, one slot per phase (Eigen 3.4's
// SparseMatrix has no move constructor: moving a band's operators would copy them).
bool LevelSetFlow::rebuild_moved_bands(const std::vector<std::vector<int>>& crossing,
                                       const std::vector<std::vector<std::pair<int, double>>>& corner_values) {
  const bool all = !initialised_;  // an exhausted band has its phase marked as moved (project)
  bool rebuilt = all;
  for (int p = 0; p < num_phases_; ++p) {
    Band& band = bands_[p];
    const bool has_band = !band.vertices.empty();
    if (has_band && !all && !crossing[p].empty() && !phase_moved_[p]) continue;
    if (has_band || !crossing[p].empty()) rebuilt = true;
    band = Band();  // an empty band is cheap to copy
    band.phase = p;
    if (crossing[p].empty()) {  // no boundary: the phase fills its components or vanished
      scheme_->clear(p);
      continue;
    }
    build_band(p, corner_values[p]);
    ++rebuilds_;
  }
  return rebuilt;
}

// Signed distances on the band by fast marching from the zero crossings. Where only a lower phase a's band also
// reaches, the bands describe the same curve and phi_p = -phi_a (the projection makes it so, and the mirrored rows
// need it): a's fresh distances are fixed seeds there, and the march covers only the rest (near junctions and
// single bands), entering the shared part no deeper than its rim.
void LevelSetFlow::redistance(Band& band, const std::vector<int>& crossing,
                              const std::vector<std::pair<int, double>>& corners) {
  const auto& t = ops_.topology;
  const int p = band.phase;
  frozen_.clear();
  for (size_t i = 0; i < band.vertices.size(); ++i) {
    const int slot = band_slot_[band.vertices[i]];
    const int e = entry_offset_[slot];
    if (entry_offset_[slot + 1] - e == 2 && entry_band_[e + 1] == p) {  // entries are in band (= phase) order
      frozen_.emplace_back(static_cast<int>(i), e);
      shared_[band.vertices[i]] = 1;
    }
  }
  for (const auto& [v, value] : corners) phi_scratch_(v) = value;
  for (int v : band.vertices) active_[v] = 1;
  seeds_ = zero_set_seeds(V_, F_, phi_scratch_, &crossing);
  for (const auto& [i, e] : frozen_) {
    const int v = band.vertices[i];
    bool rim = false;
    for (int w : t.vertex_neighbors[v]) rim = rim || !shared_[w];
    if (rim)
      seeds_.emplace_back(v, std::abs(bands_[entry_band_[e]].phi(entry_local_[e])));
    else
      active_[v] = 0;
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
  for (const auto& [v, value] : corners) phi_scratch_(v) = 0;
}

// Band b by BFS from the corners of its crossed faces, as deep as the scheme needs, then the scheme's operators.
void LevelSetFlow::build_band(int b, const std::vector<std::pair<int, double>>& seeds) {
  const auto& t = ops_.topology;
  Band& band = bands_[b];
  for (const auto& [s, value] : seeds)
    if (local_index_[s] < 0) {
      local_index_[s] = static_cast<int>(band.vertices.size());
      band.vertices.push_back(s);
      band.depth.push_back(0);
    }
  const int outer = scheme_->band_depth(options_.band_rings);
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
  band.updated_rows = static_cast<int>(std::upper_bound(band.depth.begin(), band.depth.end(), options_.band_rings - 2) -
                                       band.depth.begin());
  band.evolved.resize(band.updated_rows);
  for (int i = 0; i < band.updated_rows; ++i) band.evolved[i] = i;
  scheme_->build(b, band, local_index_);
  for (int v : band.vertices) local_index_[v] = -1;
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

// The balloon nu g and the fidelity lambda fidelity_density(g), which pushes each front back toward the input's
// boundary (grows the phase where the input had it, shrinks it elsewhere). Each grows one side and shrinks the other at
// its rate, so the projection moves the front at that rate: nu g between a grown and a shrunk phase, as in Eq. 4 with
// one U.
double LevelSetFlow::area_speed(int phase, int v) const {
  double r = (balloon_phase_[phase] ? 1.0 : -1.0) * options_.balloon * g_(v);
  if (constraints_.fidelity.size() != 0) {
    const double f = constraints_.fidelity(v) * fidelity_density(g_(v));
    r += constraints_.reference_phases(v) == phase ? f : -f;
  }
  return r;
}

// The area terms' normal speed per updated row; where the scheme steps rows apart, the mirrored and held rows.
void LevelSetFlow::share_interfaces() {
  for (auto& band : bands_) {
    band.mirrored.clear();
    band.balloon_rate.resize(band.updated_rows);
    for (int i = 0; i < band.updated_rows; ++i) band.balloon_rate(i) = area_speed(band.phase, band.vertices[i]);
  }
  if (!scheme_->steps_rows_apart()) return;
  mirrored_slot_.assign(band_vertices_.size(), 0);
  if (switches_.evolve_interfaces_once) mirror_interfaces();
  hold_rows();
  for (size_t b = 0; b < bands_.size(); ++b) scheme_->rows_changed(static_cast<int>(b), bands_[b]);
}

// A row of band b is mirrored from band a < b when a and b are the only bands at its vertex and at all of its
// neighbours (the faces its step reads), and both evolve it. The projection then leaves phi_b = -phi_a there, and
// the flow is odd in phi, so a's step is b's step negated. The balloon term is even: the projection of the two
// steps would give a's row nu_a - (nu_a + nu_b) / 2, which a now takes alone.
void LevelSetFlow::mirror_interfaces() {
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
    bands_[a].balloon_rate(ia) = 0.5 * (area_speed(a, v) - area_speed(b, v));
  }
}

// The evolved rows: the updated rows that are neither mirrored nor held. A vertex outside every tube, with no
// unconfined phase at it, is held: its phi is not stepped, so a front reaching the tube's edge settles against it
// (reinitialisation keeps it a distance) instead of pressing on it every step.
void LevelSetFlow::hold_rows() {
  auto held = [&](int v) {
    if (constraints_.free_vertices.empty() || constraints_.free_vertices[v]) return false;
    const int slot = band_slot_[v];
    if (slot >= 0 && constraints_.unconfined_phase >= 0)
      for (int e = entry_offset_[slot]; e < entry_offset_[slot + 1]; ++e)
        if (bands_[entry_band_[e]].phase == constraints_.unconfined_phase) return false;
    return true;
  };
  std::vector<char> evolved;
  for (auto& band : bands_) {
    evolved.assign(band.vertices.size(), 0);
    for (int i = 0; i < band.updated_rows; ++i) evolved[i] = !held(band.vertices[i]);
    for (const auto& m : band.mirrored) evolved[m.row] = 0;
    band.evolved.clear();
    for (int i = 0; i < band.updated_rows; ++i)
      if (evolved[i]) band.evolved.push_back(i);
  }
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
        if (e == best)
          value = 0.5 * (m2 - m1);
        else if (bands_[entry_band_[e]].phase == vertex_phases_(v))
          value = -0.5 * (m2 - m1);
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

// A phase left on a few vertices that wins no face's area majority is already gone from the face labels; its
// curve, a loop inside the faces around them, shrinks only as fast as phi relaxes there: geometrically, for
// thousands of steps where those faces are many edges long (the centre of a fan). It gives each vertex to the
// neighbouring phase with the smallest phi there, as the projection would once the loop closed. Held vertices too:
// where faces are long, a segment's core (kCoreRings mean edges deep) can be one vertex that wins no face, around
// which the loop shrinks for ever.
void LevelSetFlow::dissolve_faceless_phases(int max_vertices) {
  if (options_.keep_segments) return;
  std::vector<std::vector<int>> vertices(num_phases_);
  for (int v : band_vertices_) {
    const int p = vertex_phases_(v);
    if (phase_size_[p] <= max_vertices) vertices[p].push_back(v);
  }
  const auto& neighbours = ops_.topology.vertex_neighbors;
  for (int p = 0; p < num_phases_; ++p) {
    if (vertices[p].empty() || static_cast<int>(vertices[p].size()) != phase_size_[p]) continue;
    if ((balloon_phase_[p] ? 1.0 : -1.0) * options_.balloon > 0) continue;  // a seed the balloon grows
    std::vector<int> faces;
    for (int v : vertices[p])
      faces.insert(faces.end(), ops_.topology.vertex_faces[v].begin(), ops_.topology.vertex_faces[v].end());
    std::sort(faces.begin(), faces.end());
    faces.erase(std::unique(faces.begin(), faces.end()), faces.end());
    Faces around(static_cast<Eigen::Index>(faces.size()), 3);
    for (size_t i = 0; i < faces.size(); ++i) around.row(static_cast<Eigen::Index>(i)) = F_.row(faces[i]);
    const IntVector owner = face_labels_from_phases(around, vertex_phases_, [&](int v, int q) { return phi(v, q); });
    if ((owner.array() == p).any()) continue;
    for (int v : vertices[p]) {
      const int slot = band_slot_[v];
      int own = -1, next = -1;
      for (int e = entry_offset_[slot]; e < entry_offset_[slot + 1]; ++e) {
        const int q = bands_[entry_band_[e]].phase;
        if (q == p) {
          own = e;
          continue;
        }
        bool reached = false;
        for (int w : neighbours[v]) reached |= vertex_phases_(w) == q;
        if (reached && (next < 0 || bands_[entry_band_[e]].phi(entry_local_[e]) <
                                        bands_[entry_band_[next]].phi(entry_local_[next])))
          next = e;
      }
      if (own < 0 || next < 0) continue;
      std::swap(bands_[entry_band_[own]].phi(entry_local_[own]), bands_[entry_band_[next]].phi(entry_local_[next]));
      const int q = bands_[entry_band_[next]].phase;
      vertex_phases_(v) = q;
      --phase_size_[p];
      ++phase_size_[q];
      phase_moved_[p] = phase_moved_[q] = 1;
    }
  }
}

}  // namespace segrefine
