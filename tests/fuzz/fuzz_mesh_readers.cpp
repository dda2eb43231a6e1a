// libFuzzer target for the file readers (mesh_io.h: read_mesh, read_labels; mesh_file_check.h: check_mesh_file,
// which read_mesh runs before CGAL's readers). The first byte picks the reader, the rest is the file:
//   byte % 4  0 .off, 1 .obj, 2 .ply (read_mesh), 3 .seg (read_labels, expecting one label per line of the file
//             less byte / 4 % 3, so that both matching and mismatching counts occur)
// A reader either refuses the file with std::invalid_argument or returns what its contract promises (finite
// coordinates, vertex ids in range, labels >= -1 and the expected count); anything else aborts.
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "segrefine/mesh_io.h"

namespace {

// One scratch directory per process, in memory where the system has it.
const std::string& scratch_directory() {
  static const std::string dir = [] {
    std::string pattern = (access("/dev/shm", W_OK) == 0 ? "/dev/shm" : "/tmp") + std::string("/segrefine_fuzz_XXXXXX");
    if (!mkdtemp(pattern.data())) std::abort();
    return pattern;
  }();
  return dir;
}

void write_file(const std::string& path, const uint8_t* data, size_t size) {
  FILE* out = std::fopen(path.c_str(), "wb");
  if (!out || (size && std::fwrite(data, 1, size, out) != size) || std::fclose(out) != 0) std::abort();
}

void require(bool condition, const char* what) {
  if (!condition) {
    std::fprintf(stderr, "contract broken: %s\n", what);
    std::abort();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  static const char* const extensions[] = {".off", ".obj", ".ply", ".seg"};
  const int kind = data[0] % 4;
  const std::string path = scratch_directory() + "/input" + extensions[kind];
  write_file(path, data + 1, size - 1);
  try {
    if (kind == 3) {
      long lines = 0;
      for (size_t i = 1; i < size; ++i) lines += data[i] == '\n';
      const Eigen::Index expected = lines - data[0] / 4 % 3;
      const segrefine::IntVector labels = segrefine::read_labels(path, expected);
      require(labels.size() == expected, "read_labels returned another count than expected");
      for (Eigen::Index f = 0; f < labels.size(); ++f) require(labels(f) >= -1, "read_labels returned a label < -1");
    } else {
      segrefine::Vertices V;
      segrefine::Faces F;
      segrefine::read_mesh(path, V, F);
      require(V.rows() > 0 && F.rows() > 0, "read_mesh returned an empty mesh");
      for (Eigen::Index i = 0; i < V.size(); ++i) require(std::isfinite(V.data()[i]), "non-finite coordinate");
      for (Eigen::Index i = 0; i < F.size(); ++i)
        require(F.data()[i] >= 0 && F.data()[i] < V.rows(), "vertex id out of range");
    }
  } catch (const std::invalid_argument&) {
    // A refusal with a reason: the expected outcome for most inputs.
  }
  return 0;
}
