// Writing a triangle mesh with a label per face: PLY with a face property, OBJ with groups, OFF without labels.
#pragma once

#include <string>

#include "segrefine/types.h"

namespace segrefine::cli {

// The format comes from the extension (.ply, .obj, .off, any case).
//   .ply  ASCII PLY: vertex x, y, z (double, 17 significant digits), face vertex_indices and `int label`
//   .obj  `v` lines, then the faces grouped by label (in label order, each group in face order) under a
//         `g segment_<label>` line (segment_unlabelled for -1)
//   .off  positions and faces only
// Throws std::invalid_argument("<path>: ...") for another extension or a file that cannot be written.
void write_labelled_mesh(const std::string& path, const Vertices& V, const Faces& F, const IntVector& face_labels);

// Throws write_labelled_mesh's error for an extension it does not write (to check before long work).
void check_labelled_mesh_path(const std::string& path);

// "unlabelled" for -1, else the label's digits: the name of a segment in file and group names.
std::string segment_name(int label);

}  // namespace segrefine::cli
