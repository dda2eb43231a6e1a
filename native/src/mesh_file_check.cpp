#include "segrefine/mesh_file_check.h"

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <stdexcept>
#include <string_view>
#include <vector>

namespace segrefine {
namespace {

// The fewest bytes an element can take in ASCII: a vertex line "0 0 0\n", a face line "0\n" (refused later, with
// its own reason), a PLY value and its separator. The last line may lack its line break: one byte of slack.
constexpr long long kMinVertexBytes = 6, kMinFaceBytes = 2, kMinAsciiValueBytes = 2;

[[noreturn]] void fail(const std::string& path, const std::string& reason) {
  throw std::invalid_argument(path + ": " + reason);
}

[[noreturn]] void fail_at(const std::string& path, long line, const std::string& reason) {
  throw std::invalid_argument(path + ":" + std::to_string(line) + ": " + reason);
}

std::string quoted(std::string_view token) { return "'" + std::string(token.substr(0, 40)) + "'"; }

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\v' || c == '\f'; }

// Whole-token integer: an optional sign and decimal digits only ("1.5", "1e3" and "0x10" are not integers).
bool parse_integer(std::string_view token, long long& value) {
  std::size_t i = token.size() > 1 && (token[0] == '-' || token[0] == '+') ? 1 : 0;
  if (i == token.size()) return false;
  long long magnitude = 0;
  for (; i < token.size(); ++i) {
    if (token[i] < '0' || token[i] > '9') return false;
    if (magnitude > (std::numeric_limits<long long>::max() - 9) / 10) return false;
    magnitude = 10 * magnitude + (token[i] - '0');
  }
  value = token[0] == '-' ? -magnitude : magnitude;
  return true;
}

// Whole-token finite decimal number (no nan, inf, overflow or hexadecimal: CGAL's stream reads refuse those).
bool parse_finite(std::string_view token, double& value) {
  if (token.empty() || token.size() > 64) return false;
  for (char c : token)
    if (!((c >= '0' && c <= '9') || c == '.' || c == '-' || c == '+' || c == 'e' || c == 'E')) return false;
  char buffer[65];
  std::memcpy(buffer, token.data(), token.size());
  buffer[token.size()] = '\0';
  char* end = nullptr;
  errno = 0;
  value = std::strtod(buffer, &end);
  return end == buffer + token.size() && errno != ERANGE && std::isfinite(value);
}

std::string read_whole_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, "cannot open for reading (" + std::string(std::strerror(errno)) + ")");
  in.seekg(0, std::ios::end);
  std::string text(static_cast<std::size_t>(std::max<std::streamoff>(in.tellg(), 0)), '\0');
  in.seekg(0);
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  if (!in) fail(path, "read failed (" + std::string(std::strerror(errno)) + ")");
  return text;
}

// The non-empty lines of a text, split into tokens, with '#' comments removed (OFF and OBJ).
class Lines {
 public:
  explicit Lines(std::string_view text) : text_(text) {}

  // The next line that has a token; false at the end of the text.
  bool next(std::vector<std::string_view>& tokens) {
    while (position_ < text_.size()) {
      std::size_t end = text_.find('\n', position_);
      if (end == std::string_view::npos) end = text_.size();
      std::string_view line = text_.substr(position_, end - position_);
      position_ = end + 1;
      ++number_;
      line = line.substr(0, line.find('#'));
      tokens.clear();
      for (std::size_t i = 0; i < line.size();) {
        while (i < line.size() && is_space(line[i])) ++i;
        const std::size_t start = i;
        while (i < line.size() && !is_space(line[i])) ++i;
        if (i > start) tokens.push_back(line.substr(start, i - start));
      }
      if (!tokens.empty()) return true;
    }
    return false;
  }
  long number() const { return number_; }
  long long bytes_left() const { return static_cast<long long>(text_.size()) - static_cast<long long>(position_); }

 private:
  std::string_view text_;
  std::size_t position_ = 0;
  long number_ = 0;
};

// Checks the corner ids of a polygon after the count (OFF) and returns their number.
void require_vertex_id(const std::string& path, long line, long long face, std::string_view token, long long vertices) {
  long long id = 0;
  if (!parse_integer(token, id))
    fail_at(path, line, "face " + std::to_string(face) + ": corner " + quoted(token) + " is not a vertex index");
  if (id < 0 || id >= vertices)
    fail_at(path, line,
            "face " + std::to_string(face) + " refers to vertex " + std::to_string(id) + " but the file has " +
                std::to_string(vertices) + " vertices");
}

void require_coordinates(const std::string& path, long line, long long vertex, const std::vector<std::string_view>& t,
                         std::size_t first, std::size_t count) {
  if (t.size() < first + count)
    fail_at(path, line,
            "vertex " + std::to_string(vertex) + " has " + std::to_string(t.size() - first) + " coordinates (" +
                std::to_string(count) + " expected)");
  double value = 0;
  for (std::size_t c = first; c < first + count; ++c)
    if (!parse_finite(t[c], value))
      fail_at(path, line,
              "vertex " + std::to_string(vertex) + ": coordinate " + quoted(t[c]) + " is not a finite number");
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

MeshFileCounts check_off(const std::string& path, std::string_view text) {
  Lines lines(text);
  std::vector<std::string_view> t;
  if (!lines.next(t)) fail(path, "no OFF header");
  // CGAL's keyword: [ST][C][N][4][n]OFF.
  std::string_view keyword = t[0];
  const std::string header_keyword = quoted(keyword);
  bool homogeneous = false, dimension_given = false, textures = false, colours = false, normals = false;
  for (std::string_view prefix : {"ST", "C", "N", "4", "n"})
    if (keyword.substr(0, prefix.size()) == prefix && keyword.size() > prefix.size() + 2) {
      homogeneous |= prefix == "4";
      dimension_given |= prefix == "n";
      textures |= prefix == "ST";
      colours |= prefix == "C";
      normals |= prefix == "N";
      keyword.remove_prefix(prefix.size());
    }
  if (keyword != "OFF")
    fail_at(path, lines.number(), "not an OFF file: it starts with " + quoted(t[0]) + ", not the keyword OFF");
  // CGAL's reader finds texture coordinates after the colours, at an offset it sets only for COFF.
  if (textures && !colours)
    fail_at(path, lines.number(),
            header_keyword +
                ": texture coordinates without colours (ST without C) are misread by CGAL's OFF reader; "
                "drop the ST prefix and the texture coordinates, or save the mesh as OBJ or PLY");
  std::vector<std::string_view> rest(t.begin() + 1, t.end());
  if (!rest.empty() && rest[0] == "BINARY")
    fail_at(path, lines.number(), "binary OFF is not supported (save the mesh as ASCII OFF, OBJ or PLY)");
  auto next_values = [&]() {
    if (rest.empty() && !lines.next(rest)) fail_at(path, lines.number(), "file ends in the OFF header");
  };
  if (dimension_given) {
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

  const std::size_t dimension = homogeneous ? 4 : 3;
  // COFF: a vertex line is position, normal (N), colour, texture coordinates (ST: 2 + H of them).
  const std::size_t before_colour = dimension + (normals ? dimension : 0), after_colour = textures ? dimension - 1 : 0;
  long long vertex_colours = -1, face_colours = -1;
  for (long long v = 0; v < vertices; ++v) {
    if (!lines.next(t))
      fail_at(path, lines.number(),
              "file ends after " + std::to_string(v) + " of the header's " + std::to_string(vertices) + " vertices");
    require_coordinates(path, lines.number(), v, t, 0, dimension);
    if (homogeneous && std::strtod(std::string(t[3]).c_str(), nullptr) == 0)
      fail_at(path, lines.number(), "vertex " + std::to_string(v) + " has the homogeneous coordinate 0");
    if (!colours) continue;
    if (t.size() < before_colour + after_colour)
      fail_at(path, lines.number(),
              "vertex " + std::to_string(v) + " has " + std::to_string(t.size()) + " values where " + header_keyword +
                  " needs at least " + std::to_string(before_colour + after_colour));
    double value = 0;
    for (std::size_t k = dimension; k < t.size(); ++k)
      if ((k < before_colour || k >= t.size() - after_colour) && !parse_finite(t[k], value))
        fail_at(path, lines.number(),
                "vertex " + std::to_string(v) + ": value " + quoted(t[k]) + " is not a finite number");
    require_off_colour(path, lines.number(), "vertex " + std::to_string(v), t, before_colour, t.size() - after_colour,
                       vertex_colours);
  }
  MeshFileCounts counted{vertices, faces, 0};
  for (long long f = 0; f < faces; ++f) {
    if (!lines.next(t))
      fail_at(path, lines.number(),
              "file ends after " + std::to_string(f) + " of the header's " + std::to_string(faces) + " faces");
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
    for (long long k = 1; k <= corners; ++k) require_vertex_id(path, lines.number(), f, t[k], vertices);
    if (colours)
      require_off_colour(path, lines.number(), "face " + std::to_string(f), t, static_cast<std::size_t>(corners) + 1,
                         t.size(), face_colours);
    counted.corners += corners;
  }
  if (lines.next(t))
    fail_at(path, lines.number(),
            "the file goes on after the header's " + std::to_string(vertices) + " vertices and " +
                std::to_string(faces) + " faces (a wrong count in the header?)");
  return counted;
}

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

// --- PLY ---

struct PlyType {
  const char* name;
  const char* alias;
  int bytes;
  bool integer;
  bool is_signed;
};

constexpr PlyType kPlyTypes[] = {{"char", "int8", 1, true, true},      {"uchar", "uint8", 1, true, false},
                                 {"short", "int16", 2, true, true},    {"ushort", "uint16", 2, true, false},
                                 {"int", "int32", 4, true, true},      {"uint", "uint32", 4, true, false},
                                 {"float", "float32", 4, false, true}, {"double", "float64", 8, false, true}};

const PlyType* find_ply_type(std::string_view name) {
  for (const PlyType& type : kPlyTypes)
    if (name == type.name || name == type.alias) return &type;
  return nullptr;
}

struct PlyProperty {
  std::string name;
  const PlyType* type = nullptr;        // of the value, or of a list's items
  const PlyType* count_type = nullptr;  // lists only
};

struct PlyElement {
  std::string name;
  long long count = 0;
  std::vector<PlyProperty> properties;
  bool is_vertex() const { return name == "vertex" || name == "vertices"; }
  bool is_face() const { return name == "face" || name == "faces"; }
};

enum class PlyFormat { Ascii, LittleEndian, BigEndian };

// The first property of an element with that name (the one CGAL's reader looks up), or null.
const PlyProperty* first_ply_property(const PlyElement& element, std::string_view name) {
  for (const PlyProperty& property : element.properties)
    if (property.name == name) return &property;
  return nullptr;
}

std::string describe(const PlyProperty& property) {
  return property.count_type ? "a list of " + std::string(property.type->name) : std::string(property.type->name);
}

// Where a PLY value sits, described only when it is refused.
struct PlyPlace {
  const PlyElement* element;
  long long item;
  const PlyProperty* property;
  bool list_length;
  std::string describe() const {
    return element->name + " " + std::to_string(item) + ", property " + property->name +
           (list_length ? " (list length)" : "");
  }
};

// Reads one value of a PLY body, ASCII tokens or binary, as a double (exact for every PLY integer type).
class PlyBody {
 public:
  PlyBody(const std::string& path, std::string_view body, PlyFormat format, long first_line)
      : path_(path), body_(body), format_(format), line_(first_line) {}

  double read(const PlyType& type, const PlyPlace& place) {
    return format_ == PlyFormat::Ascii ? read_token(type, place) : read_binary(type, place);
  }
  long long bytes_left() const { return static_cast<long long>(body_.size() - position_); }
  // Only white space is left (binary files may end with a line break too).
  bool at_end() {
    skip_space();
    return position_ >= body_.size();
  }
  [[noreturn]] void fail_here(const std::string& reason) const {
    if (format_ == PlyFormat::Ascii) fail_at(path_, line_, reason);
    fail(path_, reason + " (byte " + std::to_string(position_) + " of the data)");
  }

 private:
  void skip_space() {
    while (position_ < body_.size() && is_space(body_[position_])) line_ += body_[position_++] == '\n';
  }
  double read_token(const PlyType& type, const PlyPlace& place) {
    skip_space();
    if (position_ >= body_.size()) fail_here("file ends in " + place.describe());
    const std::size_t start = position_;
    while (position_ < body_.size() && !is_space(body_[position_])) ++position_;
    const std::string_view token = body_.substr(start, position_ - start);
    if (type.integer) {
      long long value = 0;
      if (!parse_integer(token, value)) fail_here(place.describe() + ": " + quoted(token) + " is not an integer");
      return static_cast<double>(value);
    }
    double value = 0;
    if (!parse_finite(token, value)) fail_here(place.describe() + ": " + quoted(token) + " is not a finite number");
    return value;
  }
  double read_binary(const PlyType& type, const PlyPlace& place) {
    if (bytes_left() < type.bytes) fail_here("file ends in " + place.describe());
    unsigned char bytes[8];
    std::memcpy(bytes, body_.data() + position_, type.bytes);
    position_ += type.bytes;
    const bool little_host = [] {
      const std::uint16_t one = 1;
      unsigned char first;
      std::memcpy(&first, &one, 1);
      return first == 1;
    }();
    if (little_host != (format_ == PlyFormat::LittleEndian))
      for (int i = 0; i < type.bytes / 2; ++i) std::swap(bytes[i], bytes[type.bytes - 1 - i]);
    switch (type.bytes) {
      case 1:
        return type.is_signed ? double(std::int8_t(bytes[0])) : double(bytes[0]);
      case 2: {
        std::uint16_t u;
        std::memcpy(&u, bytes, 2);
        return type.is_signed ? double(std::int16_t(u)) : double(u);
      }
      case 4: {
        std::uint32_t u;
        std::memcpy(&u, bytes, 4);
        if (type.integer) return type.is_signed ? double(std::int32_t(u)) : double(u);
        float x;
        std::memcpy(&x, bytes, 4);
        if (!std::isfinite(x)) fail_here(place.describe() + " is not a finite number");
        return x;
      }
      default: {
        double x;
        std::memcpy(&x, bytes, 8);
        if (!std::isfinite(x)) fail_here(place.describe() + " is not a finite number");
        return x;
      }
    }
  }

  const std::string& path_;
  std::string_view body_;
  PlyFormat format_;
  std::size_t position_ = 0;
  long line_;
};

MeshFileCounts check_ply(const std::string& path, std::string_view text) {
  std::vector<PlyElement> elements;
  PlyFormat format = PlyFormat::Ascii;
  std::size_t position = 0;
  long line = 0;
  bool ended = false;
  while (!ended) {
    const std::size_t end = text.find('\n', position);
    if (end == std::string_view::npos) fail_at(path, line + 1, "the PLY header has no end_header line");
    std::string_view raw = text.substr(position, end - position);
    position = end + 1;
    ++line;
    std::vector<std::string_view> t;
    for (std::size_t i = 0; i < raw.size();) {
      while (i < raw.size() && is_space(raw[i])) ++i;
      const std::size_t start = i;
      while (i < raw.size() && !is_space(raw[i])) ++i;
      if (i > start) t.push_back(raw.substr(start, i - start));
    }
    if (line == 1) {
      if (t.size() != 1 || t[0] != "ply") fail_at(path, line, "not a PLY file (the first line must be 'ply')");
      continue;
    }
    if (line == 2) {
      if (t.size() != 3 || t[0] != "format") fail_at(path, line, "the second line must be 'format <type> 1.0'");
      if (t[1] == "ascii")
        format = PlyFormat::Ascii;
      else if (t[1] == "binary_little_endian")
        format = PlyFormat::LittleEndian;
      else if (t[1] == "binary_big_endian")
        format = PlyFormat::BigEndian;
      else
        fail_at(path, line, "unknown PLY format " + quoted(t[1]));
      continue;
    }
    if (t.empty()) fail_at(path, line, "empty line in the PLY header");
    if (t[0] == "comment" || t[0] == "obj_info") continue;
    if (t[0] == "end_header") {
      ended = true;
    } else if (t[0] == "element") {
      long long count = 0;
      if (t.size() != 3 || !parse_integer(t[2], count) || count < 0)
        fail_at(path, line, "an element line is 'element <name> <count>' with a non-negative count");
      elements.push_back({std::string(t[1]), count, {}});
    } else if (t[0] == "property") {
      if (elements.empty()) fail_at(path, line, "property before any element");
      PlyProperty property;
      if (t.size() == 5 && t[1] == "list") {
        property.count_type = find_ply_type(t[2]);
        property.type = find_ply_type(t[3]);
        if (!property.count_type || !property.count_type->integer)
          fail_at(path, line, "list count type " + quoted(t[2]) + " is not a PLY integer type");
        property.name = std::string(t[4]);
      } else if (t.size() == 3) {
        property.type = find_ply_type(t[1]);
        property.name = std::string(t[2]);
      } else {
        fail_at(path, line, "a property line is 'property <type> <name>' or 'property list <type> <type> <name>'");
      }
      if (!property.type) fail_at(path, line, "unknown PLY type " + quoted(t[t.size() - 2]));
      elements.back().properties.push_back(property);
    } else {
      fail_at(path, line, "unknown PLY header line " + quoted(t[0]));
    }
  }

  // What CGAL's polygon soup reader needs: x, y, z on the vertices, an int or uint index list on the faces. CGAL
  // reads every vertex element (and every face and halfedge element), a property by the first one of its name, as
  // the type it expects without checking: an integer x, a list x or a float halfedge source is a null dereference.
  const PlyElement* vertex_element = nullptr;
  const PlyElement* face_element = nullptr;
  for (const PlyElement& element : elements) {
    if (element.is_face()) face_element = &element;
    if (element.is_vertex()) {
      vertex_element = &element;
      for (const char* axis : {"x", "y", "z"}) {
        const PlyProperty* property = first_ply_property(element, axis);
        if (!property) fail(path, "the PLY " + element.name + " element has no property " + axis);
        if (property->count_type || property->type->integer)
          fail(path, "the PLY " + element.name + " property " + axis + " is " + describe(*property) +
                         " (CGAL's reader takes float or double)");
      }
    }
    if (element.name != "halfedge") continue;
    for (const char* end : {"source", "target"}) {
      const PlyProperty* property = first_ply_property(element, end);
      if (property && (property->count_type || std::string_view(property->type->name) != "uint"))
        fail(path, std::string("the PLY halfedge property ") + end + " is " + describe(*property) +
                       " (CGAL's reader takes uint)");
    }
  }
  if (!vertex_element) fail(path, "the PLY header has no vertex element");
  if (!face_element) fail(path, "mesh has no faces (the PLY header has no face element)");
  // CGAL takes the first vertex_indices if it is an int or uint list, else the first vertex_index if it is one.
  auto readable = [](const PlyProperty* p) { return p && p->count_type && p->type->integer && p->type->bytes == 4; };
  const PlyProperty* named_indices = first_ply_property(*face_element, "vertex_indices");
  const PlyProperty* named_index = first_ply_property(*face_element, "vertex_index");
  const PlyProperty* index_list = readable(named_indices) ? named_indices
                                  : readable(named_index) ? named_index
                                                          : nullptr;
  if (!index_list) {
    const PlyProperty* list = named_indices && named_indices->count_type ? named_indices
                              : named_index && named_index->count_type   ? named_index
                                                                         : nullptr;
    if (!list) fail(path, "the PLY face element has no list property vertex_indices");
    fail(path, "the PLY face list " + list->name + " holds " + std::string(list->type->name) +
                   " (CGAL's reader takes int or uint)");
  }

  // Every element must fit in the bytes after the header before any of them is walked.
  PlyBody body(path, text.substr(position), format, line + 1);
  long long needed = 0;
  for (const PlyElement& element : elements) {
    long long per_item = 0;
    for (const PlyProperty& property : element.properties)
      per_item += format == PlyFormat::Ascii ? kMinAsciiValueBytes
                                             : (property.count_type ? property.count_type : property.type)->bytes;
    if (per_item == 0) {  // an element without properties takes no bytes: only an empty one is valid
      if (element.count > 0)
        fail(path, "the PLY element " + element.name + " has " + std::to_string(element.count) +
                       " entries but no properties");
      continue;
    }
    if (element.count > (body.bytes_left() + 1 - needed) / per_item)
      fail(path, "the PLY header's " + std::to_string(element.count) + " " + element.name +
                     " elements cannot fit in the " + std::to_string(body.bytes_left()) + " bytes after the header");
    needed += per_item * element.count;
  }

  MeshFileCounts counted;
  counted.vertices = vertex_element->count;
  counted.polygons = face_element->count;
  for (const PlyElement& element : elements)
    for (long long item = 0; item < element.count; ++item)
      for (const PlyProperty& property : element.properties) {
        PlyPlace place{&element, item, &property, false};
        if (!property.count_type) {
          body.read(*property.type, place);
          continue;
        }
        place.list_length = true;
        const double length = body.read(*property.count_type, place);
        place.list_length = false;
        const long long min_bytes = format == PlyFormat::Ascii ? kMinAsciiValueBytes : property.type->bytes;
        if (length < 0 || length > double(body.bytes_left() / min_bytes))
          body.fail_here(place.describe() + ": a list of " + std::to_string(static_cast<long long>(length)) +
                         " values cannot fit in the rest of the file");
        const bool indices = &property == index_list;
        if (indices && length < 3)
          body.fail_here("face " + std::to_string(item) + " has " + std::to_string(static_cast<long long>(length)) +
                         " corners (at least 3)");
        for (long long k = 0; k < static_cast<long long>(length); ++k) {
          const double value = body.read(*property.type, place);
          if (indices && (value < 0 || value >= double(counted.vertices)))
            body.fail_here("face " + std::to_string(item) + " refers to vertex " +
                           std::to_string(static_cast<long long>(value)) + " but the file has " +
                           std::to_string(counted.vertices) + " vertices");
        }
        if (indices) counted.corners += static_cast<long long>(length);
      }
  if (!body.at_end()) body.fail_here("data after the last element the header declares (a wrong count?)");
  return counted;
}

}  // namespace

MeshFileCounts check_mesh_file(const std::string& path, const std::string& format) {
  const std::string text = read_whole_file(path);
  if (format == "off") return check_off(path, text);
  if (format == "obj") return check_obj(path, text);
  if (format == "ply") return check_ply(path, text);
  throw std::invalid_argument(path + ": unsupported mesh format '" + format + "'");
}

}  // namespace segrefine
