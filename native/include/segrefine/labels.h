// Conversions between face labels (what segmentations are) and vertex labels (where level sets live).
#pragma once

#include <functional>
#include <vector>

#include "segrefine/mesh_topology.h"

namespace segrefine {

// Vertex label = the label covering most of the vertex's incident area (numerical note 8b); ties go to the smaller
// label. The initial zero set then runs through the midpoints of edges whose ends differ, strictly between vertices:
// a boundary that followed mesh edges starts at most half an edge away from where it was.
IntVector vertex_labels_from_faces(const Vertices& V, const Faces& F, const MeshTopology& t,
                                   const IntVector& face_labels);

// Face label = the phase covering the larger part of the face's area (numerical note 12), where phase a covers the
// part of the face in which phi(., a) is smallest among the phases of the face's corners (phi linear over the face).
//   vertex_labels  #V phase of each vertex
//   phi(v, a)      level-set value of phase a at vertex v (negative inside a)
IntVector face_labels_from_phases(const Faces& F, const IntVector& vertex_labels,
                                  const std::function<double(int, int)>& phi);

// Connected components of the vertices of each label (through edges whose ends share the label).
// Returns #V component ids; `count` receives the number of components per label (indexed by label, labels >= 0).
IntVector label_components(const MeshTopology& t, const IntVector& vertex_labels, std::vector<int>& count);

}  // namespace segrefine
