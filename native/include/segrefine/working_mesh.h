// The mesh the refinement works on when the input is too coarse for its segments (too_coarse_for_segments,
// boundary_search.h): the input with its long edges split, the same surface. A level set lives on vertices, so a
// segment fewer than a few edges across (a cube's side, a cylinder's cap filled from one rim vertex) owns no vertex,
// or too few for a core, and vanishes however large it is; the working mesh gives it vertices.
#pragma once

#include <optional>
#include <vector>

#include "segrefine/mesh_topology.h"
#include "segrefine/zero_level_set.h"

namespace segrefine {

struct WorkingMesh {
  Vertices V;  // the input's vertices first, with their ids, then the split points
  Faces F;
  IntVector parent;                                 // #F: the input face each face lies in
  std::vector<Eigen::Matrix3d> corner_barycentric;  // #F: row k, corner k's coordinates in its parent face
};

// Splits every edge longer than max_edge at its midpoint, pass after pass, each face into two, three or four
// (red-green refinement, no hanging vertices), until none is. Nothing (std::nullopt) when that takes more than
// 8 #F + 64 area / max_edge^2 faces: a fan of thousands of thin faces needs a ring of faces per split of its
// spokes, and is refined as it is.
std::optional<WorkingMesh> split_long_edges(const Vertices& V, const Faces& F, double max_edge);

// Per-vertex values of the input (#V rows) at the working mesh's vertices, interpolated linearly.
Eigen::MatrixXd working_vertex_values(const WorkingMesh& w, const Faces& F, const Eigen::MatrixXd& values);
// Per-corner values of the input (3 #F rows, row 3f + k) at the working mesh's corners.
Eigen::MatrixXd working_corner_values(const WorkingMesh& w, const Eigen::MatrixXd& values);
// The input's face labels carried to the faces lying in them.
IntVector working_face_labels(const WorkingMesh& w, const IntVector& labels);
// Each input face's label: the one covering most of its area among the working faces in it.
IntVector input_face_labels(const WorkingMesh& w, int num_input_faces, const IntVector& labels);
// Curves on the working mesh as points of the input mesh: on an input edge as edge + t, elsewhere (inside an input
// face) as face + barycentric coordinates with edge -1.
ZeroLevelSet input_curves(const WorkingMesh& w, const MeshTopology& input, const Faces& F, const ZeroLevelSet& curves);

}  // namespace segrefine
