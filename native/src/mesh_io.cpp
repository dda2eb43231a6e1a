// CGAL is confined to this file and sdf_segmentation.cpp: its headers cost 30-60 s per translation unit.
#include "segrefine/mesh_io.h"

#include <CGAL/IO/polygon_soup_io.h>
#include <CGAL/Simple_cartesian.h>
#include <CGAL/assertions_behaviour.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <mutex>
#include <sstream>
#include <stdexcept>

#include "segrefine/mesh_file_check.h"

namespace segrefine {
namespace {

using Point = CGAL::Simple_cartesian<double>::Point_3;

[[noreturn]] void fail(const std::string& path, const std::string& reason) {
  throw std::invalid_argument(path + ": " + reason);
}

[[noreturn]] void fail_at(const std::string& path, long line, const std::string& reason) {
  throw std::invalid_argument(path + ":" + std::to_string(line) + ": " + reason);
}

std::string lowercase_extension(const std::string& path) {
  const auto slash = path.find_last_of("/\\");
  const auto dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  std::string ext = path.substr(dot + 1);
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}

// Says why a path cannot be read; empty files are refused here because CGAL's readers accept some of them.
void require_nonempty_file(const std::string& path) {
  std::error_code ignored;
  if (std::filesystem::is_directory(path, ignored)) fail(path, "is a directory, not a file");
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) fail(path, "cannot open for reading (" + std::string(std::strerror(errno)) + ")");
  if (in.tellg() <= 0) fail(path, "file is empty");
}

// While alive, what CGAL's readers print (std::cout, std::cerr, std::clog; its error handlers) is kept here instead
// of reaching the terminal: the command line's reason stays one line, and the text joins the reason when CGAL
// fails. The streams are process-wide, so readers take turns.
class CapturedOutput {
 public:
  CapturedOutput()
      : lock_(mutex()),
        out_(std::cout.rdbuf(text_.rdbuf())),
        err_(std::cerr.rdbuf(text_.rdbuf())),
        log_(std::clog.rdbuf(text_.rdbuf())),
        error_handler_(CGAL::set_error_handler(silent)),
        warning_handler_(CGAL::set_warning_handler(silent)) {}
  ~CapturedOutput() {
    std::cout.rdbuf(out_);
    std::cerr.rdbuf(err_);
    std::clog.rdbuf(log_);
    CGAL::set_error_handler(error_handler_);
    CGAL::set_warning_handler(warning_handler_);
  }
  CapturedOutput(const CapturedOutput&) = delete;
  CapturedOutput& operator=(const CapturedOutput&) = delete;

  // The captured lines joined by "; ", without blank ones.
  std::string joined() const {
    std::istringstream lines(text_.str());
    std::string line, out;
    while (std::getline(lines, line)) {
      const auto first = line.find_first_not_of(" \t\r");
      if (first == std::string::npos) continue;
      out += (out.empty() ? "" : "; ") + line.substr(first, line.find_last_not_of(" \t\r") - first + 1);
    }
    return out;
  }

 private:
  static std::mutex& mutex() {
    static std::mutex m;
    return m;
  }
  static void silent(const char*, const char*, const char*, int, const char*) {}

  std::lock_guard<std::mutex> lock_;
  std::ostringstream text_;
  std::streambuf* out_;
  std::streambuf* err_;
  std::streambuf* log_;
  CGAL::Failure_function error_handler_;
  CGAL::Failure_function warning_handler_;
};

std::string trim(const std::string& s) {
  const auto first = s.find_first_not_of(" \t\r\n");
  if (first == std::string::npos) return "";
  return s.substr(first, s.find_last_not_of(" \t\r\n") - first + 1);
}

}  // namespace

void read_mesh(const std::string& path, Vertices& V, Faces& F) {
  require_nonempty_file(path);
  const std::string ext = lowercase_extension(path);
  if (ext != "off" && ext != "obj" && ext != "ply")
    fail(path, "unsupported mesh format '" + ext + "' (expected .off, .obj or .ply)");

  // CGAL trusts the file's counts and crashes on some malformed headers: the whole file is checked first.
  const MeshFileCounts listed = check_mesh_file(path, ext);

  std::vector<Point> points;
  std::vector<std::vector<std::size_t>> polygons;
  bool ok = false;
  std::string printed;
  try {
    CapturedOutput captured;
    // CGAL dispatches on the extension in lower case only.
    if (ext == "off")
      ok = CGAL::IO::read_OFF(path, points, polygons);
    else if (ext == "obj")
      ok = CGAL::IO::read_OBJ(path, points, polygons);
    else
      ok = CGAL::IO::read_PLY(path, points, polygons);
    printed = captured.joined();
  } catch (const std::exception& e) {
    fail(path, std::string("not a readable .") + ext + " file (" + e.what() + ")");
  }
  if (!ok) fail(path, "not a readable ." + ext + " file" + (printed.empty() ? "" : " (CGAL: " + printed + ")"));
  if (polygons.empty()) fail(path, "mesh has no faces");
  std::size_t corners = 0;
  for (const auto& polygon : polygons) corners += polygon.size();
  if (static_cast<long long>(points.size()) != listed.vertices ||
      static_cast<long long>(polygons.size()) != listed.polygons || static_cast<long long>(corners) != listed.corners)
    fail(path, "CGAL's reader read " + std::to_string(points.size()) + " vertices, " + std::to_string(polygons.size()) +
                   " faces and " + std::to_string(corners) + " corners where the file lists " +
                   std::to_string(listed.vertices) + ", " + std::to_string(listed.polygons) + " and " +
                   std::to_string(listed.corners) + (ext == "obj" ? " (OBJ corners separated by tabs?)" : ""));

  std::size_t triangle_count = 0;
  for (std::size_t p = 0; p < polygons.size(); ++p) {
    if (polygons[p].size() < 3)
      fail(path, "face " + std::to_string(p) + " has " + std::to_string(polygons[p].size()) + " corners (at least 3)");
    for (std::size_t id : polygons[p])
      if (id >= points.size())
        fail(path, "face " + std::to_string(p) + " refers to vertex " + std::to_string(id) + " but the file has " +
                       std::to_string(points.size()) + " vertices");
    triangle_count += polygons[p].size() - 2;
  }
  if (points.size() > std::size_t(std::numeric_limits<int>::max()) ||
      triangle_count > std::size_t(std::numeric_limits<int>::max()))
    fail(path, "mesh too large for 32-bit indices");

  V.resize(static_cast<Eigen::Index>(points.size()), 3);
  for (std::size_t i = 0; i < points.size(); ++i)
    V.row(static_cast<Eigen::Index>(i)) << points[i].x(), points[i].y(), points[i].z();
  F.resize(static_cast<Eigen::Index>(triangle_count), 3);
  Eigen::Index f = 0;
  for (const auto& polygon : polygons)
    for (std::size_t k = 1; k + 1 < polygon.size(); ++k)
      F.row(f++) << int(polygon[0]), int(polygon[k]), int(polygon[k + 1]);
}

IntVector read_labels(const std::string& path, Eigen::Index expected_count) {
  require_nonempty_file(path);
  std::ifstream in(path);
  std::vector<int> labels;
  labels.reserve(static_cast<std::size_t>(std::max<Eigen::Index>(expected_count, 0)));
  std::string raw;
  long line = 0, first_blank = 0;
  while (std::getline(in, raw)) {
    ++line;
    const std::string text = trim(raw);
    if (text.empty()) {
      if (!first_blank) first_blank = line;
      continue;
    }
    if (first_blank) fail_at(path, first_blank, "empty line before the last label");
    errno = 0;
    char* end = nullptr;
    const long value = std::strtol(text.c_str(), &end, 10);
    if (end == text.c_str() || *end != '\0') fail_at(path, line, "'" + text + "' is not an integer label");
    if (errno == ERANGE || value > std::numeric_limits<int>::max())
      fail_at(path, line, "label " + text + " is out of range");
    if (value < -1) fail_at(path, line, "label " + text + " is negative (only -1, unlabelled, is allowed)");
    if (Eigen::Index(labels.size()) == expected_count)
      fail_at(path, line, "more labels than the mesh's " + std::to_string(expected_count) + " faces");
    labels.push_back(static_cast<int>(value));
  }
  if (Eigen::Index(labels.size()) != expected_count)
    fail_at(path, line + 1,
            "file ends after " + std::to_string(labels.size()) + " labels, the mesh has " +
                std::to_string(expected_count) + " faces");
  return Eigen::Map<const IntVector>(labels.data(), static_cast<Eigen::Index>(labels.size()));
}

void write_labels(const std::string& path, const IntVector& labels) {
  std::ofstream out(path);
  if (!out) fail(path, "cannot open for writing (" + std::string(std::strerror(errno)) + ")");
  for (Eigen::Index i = 0; i < labels.size(); ++i) out << labels(i) << '\n';
  if (!out.flush()) fail(path, "write failed");
}

void write_curves_obj(const std::string& path, const std::vector<CurvePolyline>& curves) {
  std::ofstream out(path);
  if (!out) fail(path, "cannot open for writing (" + std::string(std::strerror(errno)) + ")");
  out.precision(17);
  for (const auto& curve : curves)
    for (Eigen::Index i = 0; i < curve.points.rows(); ++i)
      out << "v " << curve.points(i, 0) << ' ' << curve.points(i, 1) << ' ' << curve.points(i, 2) << '\n';
  long first = 1;
  for (const auto& curve : curves) {
    if (curve.points.rows() == 0) continue;
    out << 'l';
    for (Eigen::Index i = 0; i < curve.points.rows(); ++i) out << ' ' << first + i;
    if (curve.closed) out << ' ' << first;
    out << '\n';
    first += curve.points.rows();
  }
  if (!out.flush()) fail(path, "write failed");
}

}  // namespace segrefine
