// The OBJ check of check_mesh_file: `v` and `f` lines, and the statements CGAL's OBJ reader ignores.
#include "mesh_file_parse.h"

namespace segrefine::mesh_file {
namespace {

// OBJ statements CGAL's reader accepts and ignores.
bool ignored_obj_statement(std::string_view s) {
  static const char* const names[] = {
      "vt",     "vn",       "vp",     "bevel",      "lod",       "ctech",  "c_interp", "usemap", "usemtl",
      "stech",  "d_interp", "mtllib", "shadow_obj", "trace_obj", "o",      "g",        "s",      "p",
      "cstype", "deg",      "step",   "bmat",       "con",       "curv",   "curv2",    "surf",   "parm",
      "trim",   "hole",     "scrv",   "sp",         "end",       "surf_1", "q0_1",     "q1_1",   "curv2d_1",
      "surf_2", "q0_2",     "q1_2",   "curv2d_2",   "bsp",       "bzp",    "cdc",      "cdp",    "res"};
  for (const char* name : names)
    if (s == name) return true;
  return false;
}

}  // namespace

MeshFileCounts check_obj(const std::string& path, std::string_view text) {
  Lines lines(text);
  std::vector<std::string_view> t;
  MeshFileCounts counted;
  long long largest_id = 0, largest_face = 0;
  long largest_line = 0;
  while (lines.next(t)) {
    if (t[0] == "v") {
      require_coordinates(path, lines.number(), counted.vertices, t, 1, 3);
      ++counted.vertices;
    } else if (t[0] == "f") {
      const long long face = counted.polygons;
      if (t.size() < 4)
        fail_at(path, lines.number(),
                "face " + std::to_string(face) + " has " + std::to_string(t.size() - 1) + " corners (at least 3)");
      for (std::size_t k = 1; k < t.size(); ++k) {
        // i, i/t, i//n or i/t/n: CGAL reads the vertex id i.
        const std::string_view id_token = t[k].substr(0, t[k].find('/'));
        long long id = 0;
        if (!parse_integer(id_token, id))
          fail_at(path, lines.number(),
                  "face " + std::to_string(face) + ": corner " + quoted(t[k]) + " is not a vertex index");
        if (id == 0)
          fail_at(path, lines.number(), "face " + std::to_string(face) + ": vertex id 0 (OBJ counts from 1)");
        if (id < 0 && counted.vertices + id < 0)
          fail_at(path, lines.number(),
                  "face " + std::to_string(face) + ": relative vertex id " + std::to_string(id) +
                      " goes before the first vertex");
        if (id > largest_id) largest_id = id, largest_face = face, largest_line = lines.number();
      }
      counted.corners += static_cast<long long>(t.size()) - 1;
      ++counted.polygons;
    } else if (!ignored_obj_statement(t[0])) {
      fail_at(path, lines.number(), "unknown OBJ statement " + quoted(t[0]));
    }
  }
  if (largest_id > counted.vertices)
    fail_at(path, largest_line,
            "face " + std::to_string(largest_face) + " refers to vertex " + std::to_string(largest_id) +
                " but the file has " + std::to_string(counted.vertices) + " vertices");
  return counted;
}

}  // namespace segrefine::mesh_file
