#include "mesh_file_parse.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <stdexcept>

namespace segrefine::mesh_file {

void fail(const std::string& path, const std::string& reason) { throw std::invalid_argument(path + ": " + reason); }

void fail_at(const std::string& path, long line, const std::string& reason) {
  throw std::invalid_argument(path + ":" + std::to_string(line) + ": " + reason);
}

std::string quoted(std::string_view token) { return "'" + std::string(token.substr(0, 40)) + "'"; }

void split_tokens(std::string_view line, std::vector<std::string_view>& tokens) {
  tokens.clear();
  for (std::size_t i = 0; i < line.size();) {
    while (i < line.size() && is_space(line[i])) ++i;
    const std::size_t start = i;
    while (i < line.size() && !is_space(line[i])) ++i;
    if (i > start) tokens.push_back(line.substr(start, i - start));
  }
}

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

bool Lines::next(std::vector<std::string_view>& tokens) {
  while (position_ < text_.size()) {
    std::size_t end = text_.find('\n', position_);
    if (end == std::string_view::npos) end = text_.size();
    std::string_view line = text_.substr(position_, end - position_);
    position_ = end + 1;
    ++number_;
    split_tokens(line.substr(0, line.find('#')), tokens);
    if (!tokens.empty()) return true;
  }
  return false;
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

}  // namespace segrefine::mesh_file
