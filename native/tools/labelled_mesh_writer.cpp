#include "labelled_mesh_writer.h"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <fstream>
#include <numeric>
#include <stdexcept>
#include <vector>

namespace segrefine::cli {
namespace {

std::string lower_extension(const std::string& path) {
  const auto dot = path.find_last_of('.');
  std::string ext = dot == std::string::npos ? "" : path.substr(dot);
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}

std::string number(double x) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.17g", x);
  return buffer;
}

}  // namespace

void check_labelled_mesh_path(const std::string& path) {
  const std::string ext = lower_extension(path);
  if (ext != ".ply" && ext != ".obj" && ext != ".off")
    throw std::invalid_argument(path + ": the mesh format comes from the extension: .ply, .obj or .off");
}

std::string segment_name(int label) { return label == -1 ? "unlabelled" : std::to_string(label); }

void write_labelled_mesh(const std::string& path, const Vertices& V, const Faces& F, const IntVector& face_labels) {
  check_labelled_mesh_path(path);
  const std::string ext = lower_extension(path);
  std::ofstream out(path);
  if (!out) throw std::invalid_argument(path + ": cannot write the mesh");
  auto position = [&](Eigen::Index v) { return number(V(v, 0)) + " " + number(V(v, 1)) + " " + number(V(v, 2)); };
  if (ext == ".ply") {
    out << "ply\nformat ascii 1.0\ncomment segrefine: a label per face\nelement vertex " << V.rows()
        << "\nproperty double x\nproperty double y\nproperty double z\nelement face " << F.rows()
        << "\nproperty list uchar int vertex_indices\nproperty int label\nend_header\n";
    for (Eigen::Index v = 0; v < V.rows(); ++v) out << position(v) << "\n";
    for (Eigen::Index f = 0; f < F.rows(); ++f)
      out << "3 " << F(f, 0) << " " << F(f, 1) << " " << F(f, 2) << " " << face_labels[f] << "\n";
  } else if (ext == ".obj") {
    for (Eigen::Index v = 0; v < V.rows(); ++v) out << "v " << position(v) << "\n";
    std::vector<Eigen::Index> order(F.rows());
    std::iota(order.begin(), order.end(), Eigen::Index(0));
    std::stable_sort(order.begin(), order.end(),
                     [&](Eigen::Index a, Eigen::Index b) { return face_labels[a] < face_labels[b]; });
    for (size_t k = 0; k < order.size(); ++k) {
      const Eigen::Index f = order[k];
      if (k == 0 || face_labels[f] != face_labels[order[k - 1]])
        out << "g segment_" << segment_name(face_labels[f]) << "\n";
      out << "f " << F(f, 0) + 1 << " " << F(f, 1) + 1 << " " << F(f, 2) + 1 << "\n";
    }
  } else {
    out << "OFF\n" << V.rows() << " " << F.rows() << " 0\n";
    for (Eigen::Index v = 0; v < V.rows(); ++v) out << position(v) << "\n";
    for (Eigen::Index f = 0; f < F.rows(); ++f) out << "3 " << F(f, 0) << " " << F(f, 1) << " " << F(f, 2) << "\n";
  }
  out.flush();
  if (!out) throw std::invalid_argument(path + ": cannot write the mesh");
}

}  // namespace segrefine::cli
