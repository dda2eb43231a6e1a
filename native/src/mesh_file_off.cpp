// The OFF check of check_mesh_file: keyword, counts, vertex lines and face lines as CGAL's OFF reader reads them.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <limits>

#include "mesh_file_parse.h"

namespace segrefine::mesh_file {
namespace {

// The keyword's prefixes and the header's counts.
struct OffHeader {
  std::string keyword;  // quoted, for messages
  bool homogeneous = false, dimension_given = false, textures = false, colours = false, normals = false;
  long long vertices = 0, faces = 0;
};

// A face's corner token: an integer vertex id in range.
void require_vertex_id(const std::string& path, long line, long long face, std::string_view token, long long vertices) {
  long long id = 0;
  if (!parse_integer(token, id))
    fail_at(path, line, "face " + std::to_string(face) + ": corner " + quoted(token) + " is not a vertex index");
  if (id < 0 || id >= vertices)
    fail_at(path, line,
            "face " + std::to_string(face) + " refers to vertex " + std::to_string(id) + " but the file has " +
                std::to_string(vertices) + " vertices");
}

// The colour values t[first, end) of a COFF vertex or face line as CGAL's OFF reader takes them (File_scanner_OFF):
// none, a colour-map index, or r g b [a]: integers in 0..255, or otherwise numbers in [0, 1]. It indexes its map and
// converts to unsigned char without checking, and a colour count that changes from line to line makes it read past
// the line's values: every element of a kind holds the same count. colour_count: the first element's, or -1.
void require_off_colour(const std::string& path, long line, const std::string& element,
                        const std::vector<std::string_view>& t, std::size_t first, std::size_t end,
                        long long& colour_count) {
  std::vector<double> values;
  for (std::size_t k = first; k < end; ++k) {
    double value = 0;
    if (!parse_finite(t[k], value))
      fail_at(path, line, element + ": colour value " + quoted(t[k]) + " is not a finite number");
    values.push_back(value);
  }
  const long long count = static_cast<long long>(values.size());
  if (count != 0 && count != 1 && count != 3 && count != 4)
    fail_at(path, line, element + " has " + std::to_string(count) + " colour values (COFF takes 0, 1, 3 or 4)");
  if (colour_count < 0) colour_count = count;
  if (count != colour_count)
    fail_at(path, line,
            element + " has " + std::to_string(count) + " colour values where the first has " +
                std::to_string(colour_count) + " (CGAL's reader needs the same count on every line)");
  if (count == 1 &&
      !(values[0] >= 0 && values[0] <= std::numeric_limits<int>::max() && values[0] == std::floor(values[0])))
    fail_at(path, line, element + ": colour index " + quoted(t[first]) + " is not a non-negative integer");
  if (count >= 3) {
    const bool integers = std::all_of(values.begin(), values.begin() + 3, [](double c) { return c == std::floor(c); });
    for (int c = 0; c < 3; ++c)
      if (!(values[c] >= 0 && values[c] <= (integers ? 255 : 1)))
        fail_at(path, line,
                element + ": colour value " + quoted(t[first + c]) +
                    (integers ? " is not in 0..255" : " is not in [0, 1] (colours with a fraction are 0..1)"));
  }
}

// CGAL's keyword [ST][C][N][4][n]OFF on the first line (first: its first token): the prefixes it holds.
OffHeader parse_off_keyword(const std::string& path, long line, std::string_view first) {
  OffHeader header;
  std::string_view keyword = first;
  header.keyword = quoted(keyword);
  for (std::string_view prefix : {"ST", "C", "N", "4", "n"})
    if (keyword.substr(0, prefix.size()) == prefix && keyword.size() > prefix.size() + 2) {
      header.homogeneous |= prefix == "4";
      header.dimension_given |= prefix == "n";
      header.textures |= prefix == "ST";
      header.colours |= prefix == "C";
      header.normals |= prefix == "N";
      keyword.remove_prefix(prefix.size());
    }
  if (keyword != "OFF")
    fail_at(path, line, "not an OFF file: it starts with " + quoted(first) + ", not the keyword OFF");
  // CGAL's reader finds texture coordinates after the colours, at an offset it sets only for COFF.
  if (header.textures && !header.colours)
    fail_at(path, line,
            header.keyword +
                ": texture coordinates without colours (ST without C) are misread by CGAL's OFF reader; "
                "drop the ST prefix and the texture coordinates, or save the mesh as OBJ or PLY");
  return header;
}

// The values after the keyword (rest: those on its line): [dimension] vertices faces edges, the counts held against
// the bytes that follow them.
void read_off_counts(const std::string& path, Lines& lines, std::vector<std::string_view> rest, OffHeader& header) {
  if (!rest.empty() && rest[0] == "BINARY")
    fail_at(path, lines.number(), "binary OFF is not supported (save the mesh as ASCII OFF, OBJ or PLY)");
  auto next_values = [&]() {
    if (rest.empty() && !lines.next(rest)) fail_at(path, lines.number(), "file ends in the OFF header");
  };
  if (header.dimension_given) {
    next_values();
    if (rest[0] != "3") fail_at(path, lines.number(), "OFF dimension " + quoted(rest[0]) + " (only 3 is supported)");
    rest.erase(rest.begin());
  }
  next_values();
  if (rest.size() < 2 || rest.size() > 3)
    fail_at(path, lines.number(), "the OFF counts line must hold 'vertices faces [edges]'");
  // CGAL's reader always reads an edge count, from the next line when this one has none: it would take vertex 0's
  // first value for it and read vertex 0 from what is left of its line.
  if (rest.size() == 2)
    fail_at(path, lines.number(),
            "the OFF counts line holds 2 values; CGAL's reader needs 'vertices faces edges' (edges may be 0)");
  std::array<long long, 3> counts{0, 0, 0};
  for (std::size_t k = 0; k < rest.size(); ++k)
    if (!parse_integer(rest[k], counts[k]) || counts[k] < 0)
      fail_at(path, lines.number(), "OFF count " + quoted(rest[k]) + " is not a non-negative integer");
  const long long vertices = counts[0], faces = counts[1];
  const long long capacity = lines.bytes_left() + 1;
  if (vertices > capacity / kMinVertexBytes || faces > capacity / kMinFaceBytes ||
      vertices * kMinVertexBytes + faces * kMinFaceBytes > capacity)
    fail_at(path, lines.number(),
            "the header's " + std::to_string(vertices) + " vertices and " + std::to_string(faces) +
                " faces cannot fit in the " + std::to_string(lines.bytes_left()) + " bytes that follow it");
  header.vertices = vertices;
  header.faces = faces;
}

// The header's vertex lines: coordinates, a non-zero homogeneous coordinate, and with C the values and colour.
void check_off_vertices(const std::string& path, Lines& lines, const OffHeader& header) {
  std::vector<std::string_view> t;
  const std::size_t dimension = header.homogeneous ? 4 : 3;
  // COFF: a vertex line is position, normal (N), colour, texture coordinates (ST: 2 + H of them).
  const std::size_t before_colour = dimension + (header.normals ? dimension : 0),
                    after_colour = header.textures ? dimension - 1 : 0;
  long long vertex_colours = -1;
  for (long long v = 0; v < header.vertices; ++v) {
    if (!lines.next(t))
      fail_at(
          path, lines.number(),
          "file ends after " + std::to_string(v) + " of the header's " + std::to_string(header.vertices) + " vertices");
    require_coordinates(path, lines.number(), v, t, 0, dimension);
    if (header.homogeneous && std::strtod(std::string(t[3]).c_str(), nullptr) == 0)
      fail_at(path, lines.number(), "vertex " + std::to_string(v) + " has the homogeneous coordinate 0");
    if (!header.colours) continue;
    if (t.size() < before_colour + after_colour)
      fail_at(path, lines.number(),
              "vertex " + std::to_string(v) + " has " + std::to_string(t.size()) + " values where " + header.keyword +
                  " needs at least " + std::to_string(before_colour + after_colour));
    double value = 0;
    for (std::size_t k = dimension; k < t.size(); ++k)
      if ((k < before_colour || k >= t.size() - after_colour) && !parse_finite(t[k], value))
        fail_at(path, lines.number(),
                "vertex " + std::to_string(v) + ": value " + quoted(t[k]) + " is not a finite number");
    require_off_colour(path, lines.number(), "vertex " + std::to_string(v), t, before_colour, t.size() - after_colour,
                       vertex_colours);
  }
}

// The header's face lines: a corner count of at least 3 that the line holds, vertex ids in range, with C a colour.
MeshFileCounts check_off_faces(const std::string& path, Lines& lines, const OffHeader& header) {
  std::vector<std::string_view> t;
  long long face_colours = -1;
  MeshFileCounts counted{header.vertices, header.faces, 0};
  for (long long f = 0; f < header.faces; ++f) {
    if (!lines.next(t))
      fail_at(path, lines.number(),
              "file ends after " + std::to_string(f) + " of the header's " + std::to_string(header.faces) + " faces");
    long long corners = 0;
    if (!parse_integer(t[0], corners))
      fail_at(path, lines.number(),
              "face " + std::to_string(f) + ": corner count " + quoted(t[0]) + " is not an integer");
    if (corners < 3)
      fail_at(path, lines.number(),
              "face " + std::to_string(f) + " has " + std::to_string(corners) + " corners (at least 3)");
    if (corners > static_cast<long long>(t.size()) - 1)
      fail_at(path, lines.number(),
              "face " + std::to_string(f) + " claims " + std::to_string(corners) + " corners but its line lists " +
                  std::to_string(t.size() - 1));
    for (long long k = 1; k <= corners; ++k) require_vertex_id(path, lines.number(), f, t[k], header.vertices);
    if (header.colours)
      require_off_colour(path, lines.number(), "face " + std::to_string(f), t, static_cast<std::size_t>(corners) + 1,
                         t.size(), face_colours);
    counted.corners += corners;
  }
  return counted;
}

}  // namespace

MeshFileCounts check_off(const std::string& path, std::string_view text) {
  Lines lines(text);
  std::vector<std::string_view> t;
  if (!lines.next(t)) fail(path, "no OFF header");
  OffHeader header = parse_off_keyword(path, lines.number(), t[0]);
  // CGAL's reader ends the keyword at its first other character and drops that character: a '#' right after it
  // does not start a comment there, and the comment's values become the header's counts.
  const char* after_keyword = t[0].data() + t[0].size();
  if (after_keyword < text.data() + text.size() && *after_keyword == '#')
    fail_at(path, lines.number(),
            header.keyword +
                " is followed by '#' with no space: CGAL's OFF reader would read the comment as the "
                "header's counts; put a space before the '#'");
  read_off_counts(path, lines, std::vector<std::string_view>(t.begin() + 1, t.end()), header);
  check_off_vertices(path, lines, header);
  const MeshFileCounts counted = check_off_faces(path, lines, header);
  if (lines.next(t))
    fail_at(path, lines.number(),
            "the file goes on after the header's " + std::to_string(header.vertices) + " vertices and " +
                std::to_string(header.faces) + " faces (a wrong count in the header?)");
  return counted;
}

}  // namespace segrefine::mesh_file
