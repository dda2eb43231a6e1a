// File formats: meshes (OFF, OBJ, PLY), Princeton face labels (.seg), curves (OBJ lines).
// Every reader throws std::invalid_argument("<path>: <reason>") or ("<path>:<line>: <reason>"), never aborts.
#pragma once

#include <string>
#include <vector>

#include "segrefine/types.h"

namespace segrefine {

// Reads a mesh with CGAL's polygon soup readers; the format comes from the extension (.off, .obj, .ply, any case).
// V  #V by 3 positions as stored; F  #F by 3 0-based vertex ids, in file order. A polygon with k > 3 corners
// becomes the k - 2 triangles of a fan around its first corner (so face ids shift after it: the .seg of such a
// mesh must count triangles). The file is checked before CGAL reads it (check_mesh_file: counts the file cannot
// hold, malformed headers, non-integer or out-of-range indices, non-finite coordinates, data beyond the header's
// counts); what CGAL prints while reading is captured and joins the reason when it fails. Rejected as well:
// unknown extensions, no faces. Geometry beyond finite coordinates is not validated here (see build_topology).
void read_mesh(const std::string& path, Vertices& V, Faces& F);

// Reads a Princeton .seg file: one integer label per line, one line per face, in face order. Labels are >= 0, or
// -1 for "unlabelled". Blank lines at the end are ignored. Throws "<path>:<line>: <reason>" for a non-integer line,
// a label below -1, or a line count other than expected_count.
IntVector read_labels(const std::string& path, Eigen::Index expected_count);

// Writes labels in the .seg format (one integer per line).
void write_labels(const std::string& path, const IntVector& labels);

// A curve for write_curves_obj: points  #k by 3 positions in order; closed: the last point joins the first.
struct CurvePolyline {
  Vertices points;
  bool closed = false;
};

// Writes curves as OBJ polylines: all `v` lines, then one `l` line per curve (1-based ids); a closed curve's `l`
// line repeats its first id at the end. Curves with no points are skipped.
void write_curves_obj(const std::string& path, const std::vector<CurvePolyline>& curves);

}  // namespace segrefine
