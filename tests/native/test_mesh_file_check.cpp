#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include "segrefine/mesh_file_check.h"

using namespace segrefine;

namespace {

// Writes bytes to a file in the test's temporary directory and returns its path.
std::string write_file(const std::string& name, const std::string& bytes) {
  const std::string path = (std::filesystem::temp_directory_path() / ("segrefine_check_" + name)).string();
  std::ofstream(path, std::ios::binary) << bytes;
  return path;
}

std::string reason(const std::string& path, const std::string& format) {
  try {
    check_mesh_file(path, format);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(MeshFileCheck, CountsWhatTheFileLists) {
  // A quad and a triangle: 7 corners; OBJ ids relative and with texture/normal parts.
  const std::string vertices = "0 0 0\n1 0 0\n1 1 0\n0 1 0\n";
  const auto off = check_mesh_file(write_file("a.off", "OFF\n4 2 0\n" + vertices + "4 0 1 2 3\n3 0 1 2\n"), "off");
  EXPECT_EQ(off.vertices, 4);
  EXPECT_EQ(off.polygons, 2);
  EXPECT_EQ(off.corners, 7);
  std::string obj;
  for (const char* v : {"v 0 0 0\n", "v 1 0 0\n", "v 1 1 0\n", "v 0 1 0\n"}) obj += v;
  const auto counted = check_mesh_file(write_file("a.obj", obj + "f 1/1 2/1 3/1 4/1\nf -4//1 -3 -2\n"), "obj");
  EXPECT_EQ(counted.vertices, 4);
  EXPECT_EQ(counted.polygons, 2);
  EXPECT_EQ(counted.corners, 7);
}

TEST(MeshFileCheck, BinaryPlyIsWalkedInItsByteOrder) {
  // Big endian: a list length of 3 reads as 50331648 in the wrong order, which would not fit in the file.
  std::string ply =
      "ply\nformat binary_big_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
      "element face 1\nproperty list int int vertex_indices\nend_header\n";
  auto big_endian = [](std::uint32_t x) {
    const unsigned char b[4] = {static_cast<unsigned char>(x >> 24), static_cast<unsigned char>(x >> 16),
                                static_cast<unsigned char>(x >> 8), static_cast<unsigned char>(x)};
    return std::string(reinterpret_cast<const char*>(b), 4);
  };
  const float coordinates[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  for (float c : coordinates) {
    std::uint32_t bits;
    std::memcpy(&bits, &c, 4);
    ply += big_endian(bits);
  }
  ply += big_endian(3) + big_endian(0) + big_endian(1) + big_endian(2);
  const auto counted = check_mesh_file(write_file("big.ply", ply), "ply");
  EXPECT_EQ(counted.vertices, 3);
  EXPECT_EQ(counted.corners, 3);
  std::string little = ply;
  little.replace(little.find("big"), 3, "little");
  const std::string wrong_order = reason(write_file("little.ply", little), "ply");
  EXPECT_NE(wrong_order.find("face 0, property vertex_indices: a list of 50331648 values cannot fit"),
            std::string::npos)
      << wrong_order;
  const std::string out_of_range = ply.substr(0, ply.size() - 4) + big_endian(7);
  EXPECT_NE(reason(write_file("range.ply", out_of_range), "ply").find("face 0 refers to vertex 7"), std::string::npos);
}

TEST(MeshFileCheck, AbsurdCountsAreRefusedFromTheHeaderAlone) {
  // The header claims more than the file could hold: refused with the header's line, nothing walked.
  const std::string message = reason(write_file("huge.off", "OFF\n1000000000000 1 0\n0 0 0\n"), "off");
  EXPECT_NE(message.find(":2: the header's 1000000000000 vertices"), std::string::npos) << message;
  EXPECT_NE(message.find("cannot fit in the 6 bytes"), std::string::npos) << message;
  EXPECT_NE(reason(write_file("x.stl", "solid\n"), "stl").find("unsupported mesh format 'stl'"), std::string::npos);
}
