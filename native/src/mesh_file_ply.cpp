// The PLY check of check_mesh_file: the header grammar, the elements and properties CGAL's PLY reader takes without
// checking, and every value of the ASCII or binary body.
#include <cmath>
#include <cstdint>
#include <cstring>
#include <utility>

#include "mesh_file_parse.h"

namespace segrefine::mesh_file {
namespace {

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

// The type of that name or alias, or null.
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

// The elements the header declares, the body's format and where the body starts.
struct PlyHeader {
  std::vector<PlyElement> elements;
  PlyFormat format = PlyFormat::Ascii;
  std::size_t body_start = 0;  // the byte after the end_header line
  long lines = 0;              // the header's line count
};

// The elements CGAL's reader builds the mesh from, and the face list it takes the corners from.
struct PlyMesh {
  const PlyElement* vertices = nullptr;
  const PlyElement* faces = nullptr;
  const PlyProperty* index_list = nullptr;
};

// The first property of an element with that name (the one CGAL's reader looks up), or null.
const PlyProperty* first_ply_property(const PlyElement& element, std::string_view name) {
  for (const PlyProperty& property : element.properties)
    if (property.name == name) return &property;
  return nullptr;
}

// A property's type as messages name it.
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

// The second header line, 'format <type> 1.0'.
PlyFormat parse_ply_format(const std::string& path, long line, const std::vector<std::string_view>& t) {
  if (t.size() != 3 || t[0] != "format") fail_at(path, line, "the second line must be 'format <type> 1.0'");
  if (t[1] == "ascii") return PlyFormat::Ascii;
  if (t[1] == "binary_little_endian") return PlyFormat::LittleEndian;
  if (t[1] == "binary_big_endian") return PlyFormat::BigEndian;
  fail_at(path, line, "unknown PLY format " + quoted(t[1]));
}

// A header line 'property <type> <name>' or 'property list <count type> <type> <name>'.
PlyProperty parse_ply_property(const std::string& path, long line, const std::vector<std::string_view>& t) {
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
  return property;
}

// The header up to its end_header line: the grammar, the elements and their properties.
PlyHeader parse_ply_header(const std::string& path, std::string_view text) {
  PlyHeader header;
  std::vector<std::string_view> t;
  for (bool ended = false; !ended;) {
    const std::size_t end = text.find('\n', header.body_start);
    if (end == std::string_view::npos) fail_at(path, header.lines + 1, "the PLY header has no end_header line");
    split_tokens(text.substr(header.body_start, end - header.body_start), t);
    header.body_start = end + 1;
    const long line = ++header.lines;
    if (line == 1) {
      if (t.size() != 1 || t[0] != "ply") fail_at(path, line, "not a PLY file (the first line must be 'ply')");
      continue;
    }
    if (line == 2) {
      header.format = parse_ply_format(path, line, t);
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
      header.elements.push_back({std::string(t[1]), count, {}});
    } else if (t[0] == "property") {
      if (header.elements.empty()) fail_at(path, line, "property before any element");
      header.elements.back().properties.push_back(parse_ply_property(path, line, t));
    } else {
      fail_at(path, line, "unknown PLY header line " + quoted(t[0]));
    }
  }
  return header;
}

// The properties of an element that CGAL's reader takes as the type it expects: x, y, z of a vertex element as float
// or double, source and target of a halfedge element as uint (otherwise a null dereference).
void require_ply_property_types(const std::string& path, const PlyElement& element) {
  if (element.is_vertex())
    for (const char* axis : {"x", "y", "z"}) {
      const PlyProperty* property = first_ply_property(element, axis);
      if (!property) fail(path, "the PLY " + element.name + " element has no property " + axis);
      if (property->count_type || property->type->integer)
        fail(path, "the PLY " + element.name + " property " + axis + " is " + describe(*property) +
                       " (CGAL's reader takes float or double)");
    }
  if (element.name != "halfedge") return;
  for (const char* end : {"source", "target"}) {
    const PlyProperty* property = first_ply_property(element, end);
    if (property && (property->count_type || std::string_view(property->type->name) != "uint"))
      fail(path, std::string("the PLY halfedge property ") + end + " is " + describe(*property) +
                     " (CGAL's reader takes uint)");
  }
}

// CGAL takes the first vertex_indices if it is an int or uint list, else the first vertex_index if it is one.
const PlyProperty* find_ply_index_list(const std::string& path, const PlyElement& face_element) {
  auto readable = [](const PlyProperty* p) { return p && p->count_type && p->type->integer && p->type->bytes == 4; };
  const PlyProperty* named_indices = first_ply_property(face_element, "vertex_indices");
  const PlyProperty* named_index = first_ply_property(face_element, "vertex_index");
  if (readable(named_indices)) return named_indices;
  if (readable(named_index)) return named_index;
  const PlyProperty* list = named_indices && named_indices->count_type ? named_indices
                            : named_index && named_index->count_type   ? named_index
                                                                       : nullptr;
  if (!list) fail(path, "the PLY face element has no list property vertex_indices");
  fail(path, "the PLY face list " + list->name + " holds " + std::string(list->type->name) +
                 " (CGAL's reader takes int or uint)");
}

// What CGAL's polygon soup reader needs: x, y, z on the vertices, an int or uint index list on the faces. CGAL reads
// every vertex element (and every face and halfedge element), a property by the first one of its name.
PlyMesh find_ply_mesh(const std::string& path, const std::vector<PlyElement>& elements) {
  PlyMesh mesh;
  for (const PlyElement& element : elements) {
    if (element.is_face()) mesh.faces = &element;
    if (element.is_vertex()) mesh.vertices = &element;
    require_ply_property_types(path, element);
  }
  if (!mesh.vertices) fail(path, "the PLY header has no vertex element");
  if (!mesh.faces) fail(path, "mesh has no faces (the PLY header has no face element)");
  mesh.index_list = find_ply_index_list(path, *mesh.faces);
  return mesh;
}

// Every element must fit in the bytes after the header (bytes) before any of them is walked.
void require_ply_sizes(const std::string& path, const PlyHeader& header, long long bytes) {
  long long needed = 0;
  for (const PlyElement& element : header.elements) {
    long long per_item = 0;
    for (const PlyProperty& property : element.properties)
      per_item += header.format == PlyFormat::Ascii
                      ? kMinAsciiValueBytes
                      : (property.count_type ? property.count_type : property.type)->bytes;
    if (per_item == 0) {  // an element without properties takes no bytes: only an empty one is valid
      if (element.count > 0)
        fail(path, "the PLY element " + element.name + " has " + std::to_string(element.count) +
                       " entries but no properties");
      continue;
    }
    if (element.count > (bytes + 1 - needed) / per_item)
      fail(path, "the PLY header's " + std::to_string(element.count) + " " + element.name +
                     " elements cannot fit in the " + std::to_string(bytes) + " bytes after the header");
    needed += per_item * element.count;
  }
}

// One list value: its length against the bytes left, then its items; a face's corners (indices: the index list)
// at least 3 and in range. Returns the length.
long long read_ply_list(PlyBody& body, PlyFormat format, PlyPlace place, bool indices, long long vertices) {
  const PlyProperty& property = *place.property;
  place.list_length = true;
  const double length = body.read(*property.count_type, place);
  place.list_length = false;
  const long long min_bytes = format == PlyFormat::Ascii ? kMinAsciiValueBytes : property.type->bytes;
  if (length < 0 || length > double(body.bytes_left() / min_bytes))
    body.fail_here(place.describe() + ": a list of " + std::to_string(static_cast<long long>(length)) +
                   " values cannot fit in the rest of the file");
  if (indices && length < 3)
    body.fail_here("face " + std::to_string(place.item) + " has " + std::to_string(static_cast<long long>(length)) +
                   " corners (at least 3)");
  for (long long k = 0; k < static_cast<long long>(length); ++k) {
    const double value = body.read(*property.type, place);
    if (indices && (value < 0 || value >= double(vertices)))
      body.fail_here("face " + std::to_string(place.item) + " refers to vertex " +
                     std::to_string(static_cast<long long>(value)) + " but the file has " + std::to_string(vertices) +
                     " vertices");
  }
  return static_cast<long long>(length);
}

// Every value of every element in file order, then nothing but white space. Returns the corners of the faces.
long long read_ply_values(PlyBody& body, const PlyHeader& header, const PlyMesh& mesh) {
  long long corners = 0;
  for (const PlyElement& element : header.elements)
    for (long long item = 0; item < element.count; ++item)
      for (const PlyProperty& property : element.properties) {
        const PlyPlace place{&element, item, &property, false};
        if (!property.count_type) {
          body.read(*property.type, place);
          continue;
        }
        const bool indices = &property == mesh.index_list;
        const long long length = read_ply_list(body, header.format, place, indices, mesh.vertices->count);
        if (indices) corners += length;
      }
  if (!body.at_end()) body.fail_here("data after the last element the header declares (a wrong count?)");
  return corners;
}

}  // namespace

MeshFileCounts check_ply(const std::string& path, std::string_view text) {
  const PlyHeader header = parse_ply_header(path, text);
  const PlyMesh mesh = find_ply_mesh(path, header.elements);
  PlyBody body(path, text.substr(header.body_start), header.format, header.lines + 1);
  require_ply_sizes(path, header, body.bytes_left());
  MeshFileCounts counted;
  counted.vertices = mesh.vertices->count;
  counted.polygons = mesh.faces->count;
  counted.corners = read_ply_values(body, header, mesh);
  return counted;
}

}  // namespace segrefine::mesh_file
