// The per-format checks behind check_mesh_file (mesh_file_check.h) and what they share: failure messages with the
// path and line, whole-token numbers, the line tokenizer of OFF and OBJ, and the smallest sizes of elements.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "segrefine/mesh_file_check.h"

namespace segrefine::mesh_file {

// The fewest bytes an element can take in ASCII: a vertex line "0 0 0\n", a face line "0\n" (refused later, with
// its own reason), a PLY value and its separator. The last line may lack its line break: one byte of slack.
constexpr long long kMinVertexBytes = 6, kMinFaceBytes = 2, kMinAsciiValueBytes = 2;

// Throws std::invalid_argument("<path>: <reason>").
[[noreturn]] void fail(const std::string& path, const std::string& reason);

// Throws std::invalid_argument("<path>:<line>: <reason>").
[[noreturn]] void fail_at(const std::string& path, long line, const std::string& reason);

// A token as messages show it: in single quotes, at most 40 characters.
std::string quoted(std::string_view token);

inline bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\v' || c == '\f'; }

// The white-space separated tokens of a line (tokens is cleared first).
void split_tokens(std::string_view line, std::vector<std::string_view>& tokens);

// Whole-token integer: an optional sign and decimal digits only ("1.5", "1e3" and "0x10" are not integers).
bool parse_integer(std::string_view token, long long& value);

// Whole-token finite decimal number (no nan, inf, overflow or hexadecimal: CGAL's stream reads refuse those).
bool parse_finite(std::string_view token, double& value);

// The non-empty lines of a text, split into tokens, with '#' comments removed (OFF and OBJ).
class Lines {
 public:
  explicit Lines(std::string_view text) : text_(text) {}

  // The next line that has a token; false at the end of the text.
  bool next(std::vector<std::string_view>& tokens);
  long number() const { return number_; }
  long long bytes_left() const { return static_cast<long long>(text_.size()) - static_cast<long long>(position_); }

 private:
  std::string_view text_;
  std::size_t position_ = 0;
  long number_ = 0;
};

// The coordinates t[first, first + count) of a vertex line (OFF and OBJ): present and finite numbers.
void require_coordinates(const std::string& path, long line, long long vertex, const std::vector<std::string_view>& t,
                         std::size_t first, std::size_t count);

// The checks of one format on the whole text of a file (mesh_file_off.cpp, mesh_file_obj.cpp, mesh_file_ply.cpp).
MeshFileCounts check_off(const std::string& path, std::string_view text);
MeshFileCounts check_obj(const std::string& path, std::string_view text);
MeshFileCounts check_ply(const std::string& path, std::string_view text);

}  // namespace segrefine::mesh_file
