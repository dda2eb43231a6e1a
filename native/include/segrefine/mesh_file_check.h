// Structural checks of mesh files before CGAL's readers see them (docs/reliability.md, "Input validation").
// CGAL's readers trust a file: they allocate the counts a header states before reading a single element (an OFF
// face line claiming 2^31 corners allocates 16 GB), crash on some malformed PLY headers (a property before any
// element), read "1.5" as the index 1, and stop silently after the counts an OFF header gives. These checks read the
// whole file once, without storing it, and refuse such files with the line and token at fault.
#pragma once

#include <string>

namespace segrefine {

// What a file checked by check_mesh_file lists: read_mesh compares CGAL's result against it.
struct MeshFileCounts {
  long long vertices = 0;
  long long polygons = 0;
  long long corners = 0;  // over all polygons
};

// format: "off", "obj" or "ply" (lower case). Checked, per format:
// - OFF (ASCII; OFF BINARY is refused): the keyword (OFF with CGAL's prefixes ST, C, N, 4, n for dimension 3),
//   the counts line, every vertex line (its coordinates finite numbers), every face line (a corner count of at
//   least 3 that the line holds, then integer vertex ids in range), nothing after the header's last face.
// - OBJ: every `v` line (3 finite coordinates), every `f` line (at least 3 corners `i`, `i/t`, `i//n` or `i/t/n`
//   with i a non-zero integer whose vertex exists, negative ids counting back from the last vertex).
// - PLY (ascii, binary_little_endian, binary_big_endian): the header grammar (ply, format, element, property,
//   property list, comment, obj_info, end_header; a property needs an element before it), a vertex element with
//   x, y, z and a face element with an int or uint list vertex_indices (or vertex_index); then every value of every
//   element (integers where the type is an integer, finite coordinates, list lengths the file can hold, vertex ids in
//   range) and no data after the last element.
// Counts are refused before anything is walked when the elements they state cannot fit in the file (an ASCII
// vertex takes at least 6 bytes, a face at least 8, a PLY value at least 2 bytes in ASCII or its type's size in
// binary). Throws std::invalid_argument("<path>:<line>: <reason>") (or "<path>: <reason>" for binary data).
MeshFileCounts check_mesh_file(const std::string& path, const std::string& format);

}  // namespace segrefine
