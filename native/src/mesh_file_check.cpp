// check_mesh_file: the whole file read once, then the check of its format (mesh_file_off.cpp, mesh_file_obj.cpp,
// mesh_file_ply.cpp).
#include "segrefine/mesh_file_check.h"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <stdexcept>

#include "mesh_file_parse.h"

namespace segrefine {
namespace {

// The file's bytes, or a refusal naming why it cannot be read.
std::string read_whole_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) mesh_file::fail(path, "cannot open for reading (" + std::string(std::strerror(errno)) + ")");
  in.seekg(0, std::ios::end);
  std::string text(static_cast<std::size_t>(std::max<std::streamoff>(in.tellg(), 0)), '\0');
  in.seekg(0);
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  if (!in) mesh_file::fail(path, "read failed (" + std::string(std::strerror(errno)) + ")");
  return text;
}

}  // namespace

MeshFileCounts check_mesh_file(const std::string& path, const std::string& format) {
  const std::string text = read_whole_file(path);
  if (format == "off") return mesh_file::check_off(path, text);
  if (format == "obj") return mesh_file::check_obj(path, text);
  if (format == "ply") return mesh_file::check_ply(path, text);
  throw std::invalid_argument(path + ": unsupported mesh format '" + format + "'");
}

}  // namespace segrefine
