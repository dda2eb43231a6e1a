// Between refine()'s labels and the flow's phases: one phase per label (the unlabelled -1 included), or the two
// colours of the paper's single level set; and back, from the flow's final phases to labels, curves' labels
// included.
#pragma once

#include <map>
#include <vector>

#include "segrefine/level_set_flow.h"
#include "segrefine/mesh_topology.h"
#include "segrefine/refine.h"

namespace segrefine {

struct PhaseMap {
  bool single_level_set = false;
  std::vector<int> labels;          // the input's labels, increasing (one phase each unless single_level_set)
  std::vector<int> label_of_phase;  // single_level_set: {0, 1}, the colours
  std::map<int, int> phase_of_label;
  int num_phases() const { return static_cast<int>(label_of_phase.size()); }
  // The phases the balloon grows (1): every labelled segment, or colour 0 of the single level set; it shrinks the
  // others (0): the unlabelled region, or colour 1.
  std::vector<char> balloon_phases() const;
  // The phase of the unlabelled faces, -1 when there is none (or in single level set mode).
  int unlabelled_phase() const;
  IntVector phases_of(const IntVector& face_labels) const;
};

// Throws std::invalid_argument when single_level_set and the segment adjacency graph has an odd cycle.
PhaseMap map_phases(const MeshTopology& t, const IntVector& face_labels, bool single_level_set);

// The final labels from the flow's phases: result.vertex_labels, result.face_labels, and `curves` renamed from
// phases to labels (label_a < label_b). initial_vertex_labels: the input's vertex labels (single level set mode
// names each colour component after them); keep_segments: a segment keeps a face even when it wins no face's area.
void labels_from_phases(const PhaseMap& map, const Faces& F, const MeshTopology& t, const LevelSetFlow& flow,
                        const IntVector& initial_vertex_labels, bool keep_segments, ZeroLevelSet& curves,
                        RefineResult& result);

}  // namespace segrefine
