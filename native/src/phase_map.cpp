#include "phase_map.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "segrefine/labels.h"

namespace segrefine {
namespace {

// Two colours for the segment adjacency graph (the paper's single U), or a clear error naming an odd cycle's edge.
std::map<int, int> two_colouring(const MeshTopology& t, const IntVector& face_labels) {
  std::map<int, std::vector<int>> adjacent;
  for (Eigen::Index e = 0; e < t.edges.rows(); ++e) {
    const int f = t.edge_faces(e, 0), g = t.edge_faces(e, 1);
    if (g < 0 || face_labels(f) == face_labels(g)) continue;
    adjacent[face_labels(f)].push_back(face_labels(g));
    adjacent[face_labels(g)].push_back(face_labels(f));
  }
  std::map<int, int> colour;
  for (Eigen::Index f = 0; f < face_labels.size(); ++f) {
    if (colour.count(face_labels(f))) continue;
    std::vector<int> queue = {face_labels(f)};
    colour[face_labels(f)] = 0;
    for (size_t head = 0; head < queue.size(); ++head) {
      const int a = queue[head];
      for (int b : adjacent[a]) {
        auto it = colour.find(b);
        if (it == colour.end()) {
          colour[b] = 1 - colour[a];
          queue.push_back(b);
        } else if (it->second == colour[a]) {
          std::ostringstream s;
          s << "single_level_set needs a two-colourable segmentation, but segments " << a << " and " << b
            << " are adjacent and close an odd cycle; use the default multi-phase mode";
          throw std::invalid_argument(s.str());
        }
      }
    }
  }
  return colour;
}

// Single level set: each component of a colour takes the original label most of its (originally same-coloured)
// vertices had; each curve side the label of a vertex of its first crossed face on that side.
void single_level_set_labels(const PhaseMap& map, const Faces& F, const MeshTopology& t, const IntVector& phases,
                             const IntVector& face_phases, const IntVector& initial_vertex_labels, ZeroLevelSet& curves,
                             RefineResult& result) {
  std::vector<int> count;
  const IntVector component = label_components(t, phases, count);
  std::map<int, std::map<int, int>> votes;
  for (int v = 0; v < t.num_vertices; ++v)
    if (map.phase_of_label.at(initial_vertex_labels(v)) == phases(v)) ++votes[component(v)][initial_vertex_labels(v)];
  std::map<int, int> label_of_component;
  for (const auto& [c, count] : votes)
    label_of_component[c] =
        std::max_element(count.begin(), count.end(), [](auto& a, auto& b) { return a.second < b.second; })->first;
  for (int v = 0; v < t.num_vertices; ++v) {
    auto it = label_of_component.find(component(v));
    result.vertex_labels(v) = it != label_of_component.end() ? it->second : initial_vertex_labels(v);
  }
  for (int f = 0; f < t.num_faces; ++f) {
    result.face_labels(f) = result.vertex_labels(F(f, 0));
    for (int k = 0; k < 3; ++k)
      if (phases(F(f, k)) == face_phases(f)) result.face_labels(f) = result.vertex_labels(F(f, k));
  }
  for (auto& c : curves.curves) {
    const CurvePoint& p = c.points.front();
    for (int k = 0; k < 3; ++k) {
      const int v = F(p.face, k);
      (phases(v) == c.label_a ? c.label_a : c.label_b) = result.vertex_labels(v);
    }
  }
}

// A kept segment may be too small to win any face's area majority: give it the incident face where its phi is
// smallest (deepest inside), so it survives in the face labels too.
void keep_a_face_per_phase(const MeshTopology& t, const Faces& F, const LevelSetFlow& flow, IntVector& face_phases) {
  const IntVector& phases = flow.vertex_phases();
  std::vector<char> has_face(flow.num_phases(), 0);
  for (int f = 0; f < t.num_faces; ++f) has_face[face_phases(f)] = 1;
  for (int v = 0; v < t.num_vertices; ++v) {
    const int p = phases(v);
    if (has_face[p]) continue;
    int best = t.vertex_faces[v][0];
    double best_phi = INFINITY;
    for (int f : t.vertex_faces[v]) {
      double sum = 0;
      for (int k = 0; k < 3; ++k) sum += flow.phi(F(f, k), p);
      if (sum < best_phi) best_phi = sum, best = f;
    }
    face_phases(best) = p;
    has_face[p] = 1;
  }
}

}  // namespace

std::vector<char> PhaseMap::balloon_phases() const {
  std::vector<char> balloon(num_phases(), 1);
  if (single_level_set)
    balloon[1] = 0;
  else if (unlabelled_phase() >= 0)
    balloon[unlabelled_phase()] = 0;
  return balloon;
}

int PhaseMap::unlabelled_phase() const {
  return !single_level_set && phase_of_label.count(-1) ? phase_of_label.at(-1) : -1;
}

IntVector PhaseMap::phases_of(const IntVector& face_labels) const {
  IntVector phases(face_labels.size());
  for (Eigen::Index f = 0; f < face_labels.size(); ++f) phases(f) = phase_of_label.at(face_labels(f));
  return phases;
}

PhaseMap map_phases(const MeshTopology& t, const IntVector& face_labels, bool single_level_set) {
  PhaseMap map;
  map.single_level_set = single_level_set;
  std::map<int, int> present;
  for (Eigen::Index f = 0; f < face_labels.size(); ++f) present.emplace(face_labels(f), 0);
  for (const auto& [label, unused] : present) map.labels.push_back(label);
  if (single_level_set) {
    map.phase_of_label = two_colouring(t, face_labels);
    map.label_of_phase = {0, 1};
  } else {
    map.label_of_phase = map.labels;
    for (size_t p = 0; p < map.labels.size(); ++p) map.phase_of_label[map.labels[p]] = static_cast<int>(p);
  }
  return map;
}

void labels_from_phases(const PhaseMap& map, const Faces& F, const MeshTopology& t, const LevelSetFlow& flow,
                        const IntVector& initial_vertex_labels, bool keep_segments, ZeroLevelSet& curves,
                        RefineResult& result) {
  const IntVector& phases = flow.vertex_phases();
  IntVector face_phases = face_labels_from_phases(F, phases, [&](int v, int phase) { return flow.phi(v, phase); });
  result.vertex_labels.resize(t.num_vertices);
  result.face_labels.resize(t.num_faces);
  if (map.single_level_set) {
    single_level_set_labels(map, F, t, phases, face_phases, initial_vertex_labels, curves, result);
  } else {
    for (int v = 0; v < t.num_vertices; ++v) result.vertex_labels(v) = map.label_of_phase[phases(v)];
    if (keep_segments) keep_a_face_per_phase(t, F, flow, face_phases);
    for (int f = 0; f < t.num_faces; ++f) result.face_labels(f) = map.label_of_phase[face_phases(f)];
    for (auto& c : curves.curves) {
      c.label_a = map.label_of_phase[c.label_a];
      c.label_b = map.label_of_phase[c.label_b];
    }
  }
  for (auto& c : curves.curves)
    if (c.label_a > c.label_b) std::swap(c.label_a, c.label_b);
}

}  // namespace segrefine
