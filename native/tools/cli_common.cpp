#include "cli_common.h"

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace segrefine::cli {
namespace {

const OptionSpec* find_spec(const std::vector<OptionSpec>& specs, const std::string& name) {
  for (const auto& spec : specs)
    if (spec.name == name) return &spec;
  return nullptr;
}

bool looks_like_option(const std::string& arg) { return arg.size() > 1 && arg[0] == '-' && !std::isdigit(arg[1]); }

}  // namespace

std::string ParsedArgs::value(const std::string& name, const std::string& fallback) const {
  const auto it = options.find(name);
  return it == options.end() || it->second.empty() ? fallback : it->second.front();
}

ParsedArgs parse_args(int argc, char** argv, const CommandSpec& command) {
  const auto& positional_names = command.positional_names;
  const auto& specs = command.options;
  ParsedArgs parsed;
  for (int i = 1; i < argc; ++i) {
    std::string arg = argv[i];
    if (arg == "--help" || arg == "-h") {
      parsed.help = true;
      return parsed;
    }
    if (!looks_like_option(arg)) {
      parsed.positional.push_back(arg);
      continue;
    }
    std::string inline_value;
    const bool has_inline = arg.rfind("--", 0) == 0 && arg.find('=') != std::string::npos;
    if (has_inline) inline_value = arg.substr(arg.find('=') + 1), arg = arg.substr(0, arg.find('='));
    const OptionSpec* spec = find_spec(specs, arg);
    if (!spec) throw std::invalid_argument("unknown option " + arg + " (see --help)");
    if (parsed.has(arg)) throw std::invalid_argument(arg + " given twice");
    auto& values = parsed.options[arg];
    if (spec->value_count == 0) {
      if (has_inline) throw std::invalid_argument(arg + " takes no value");
      continue;
    }
    if (has_inline) {
      values.push_back(inline_value);
    } else {
      while (i + 1 < argc && !looks_like_option(argv[i + 1])) {
        values.push_back(argv[++i]);
        if (spec->value_count == 1) break;
      }
    }
    if (values.empty()) throw std::invalid_argument(arg + " needs a value (" + spec->value_name + ")");
  }
  for (std::size_t k = positional_names.size(); k < parsed.positional.size(); ++k)
    throw std::invalid_argument("unexpected argument '" + parsed.positional[k] + "' (see --help)");
  if (parsed.positional.size() < positional_names.size())
    throw std::invalid_argument("missing " + positional_names[parsed.positional.size()] + " (see --help)");
  for (const auto& spec : specs)
    if (spec.required && !parsed.has(spec.name))
      throw std::invalid_argument("missing " + spec.name + " " + spec.value_name + " (see --help)");
  return parsed;
}

int print_help(const CommandSpec& command) {
  std::ostringstream out;
  out << "usage: segrefine " << command.name;
  for (const auto& name : command.positional_names) out << ' ' << name;
  for (const auto& spec : command.options) {
    out << ' ' << (spec.required ? "" : "[") << spec.name;
    if (spec.value_count != 0) out << ' ' << spec.value_name << (spec.value_count < 0 ? " [...]" : "");
    out << (spec.required ? "" : "]");
  }
  out << "\n\n" << command.description << "\n\noptions:\n";
  for (const auto& spec : command.options) {
    std::string left = spec.name + (spec.value_count != 0 ? " " + spec.value_name : "");
    if (left.size() < 22) left.resize(22, ' ');
    out << "  " << left << ' ' << spec.help << '\n';
  }
  out << "  --help                 this text\n";
  std::fputs(out.str().c_str(), stdout);
  return 0;
}

int parse_int(const std::string& option, const std::string& text) {
  errno = 0;
  char* end = nullptr;
  const long value = std::strtol(text.c_str(), &end, 10);
  if (text.empty() || *end != '\0') throw std::invalid_argument(option + ": '" + text + "' is not an integer");
  if (errno == ERANGE || value < std::numeric_limits<int>::min() || value > std::numeric_limits<int>::max())
    throw std::invalid_argument(option + ": " + text + " is out of range");
  return static_cast<int>(value);
}

double parse_double(const std::string& option, const std::string& text) {
  errno = 0;
  char* end = nullptr;
  const double value = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || !std::isfinite(value))
    throw std::invalid_argument(option + ": '" + text + "' is not a finite number");
  return value;
}

std::string one_line(const std::string& message) {
  std::string out = message;
  for (char& c : out)
    if (c == '\n' || c == '\r') c = ' ';
  while (!out.empty() && out.back() == ' ') out.pop_back();
  return out;
}

JsonWriter& JsonWriter::key(const std::string& name) {
  before_value();
  write_string(name);
  out_ << ": ";
  after_key_ = true;
  return *this;
}

JsonWriter& JsonWriter::value(double x) {
  if (!std::isfinite(x)) return null();
  before_value();
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.10g", x);
  out_ << buffer;
  return *this;
}

JsonWriter& JsonWriter::value(long long x) {
  before_value();
  out_ << x;
  return *this;
}

JsonWriter& JsonWriter::value(bool x) {
  before_value();
  out_ << (x ? "true" : "false");
  return *this;
}

JsonWriter& JsonWriter::value(const std::string& s) {
  before_value();
  write_string(s);
  return *this;
}

void JsonWriter::write_string(const std::string& s) {
  out_ << '"';
  for (unsigned char c : s) {
    if (c == '"' || c == '\\') {
      out_ << '\\' << c;
    } else if (c < 0x20) {
      char buffer[8];
      std::snprintf(buffer, sizeof buffer, "\\u%04x", c);
      out_ << buffer;
    } else {
      out_ << c;
    }
  }
  out_ << '"';
}

JsonWriter& JsonWriter::null() {
  before_value();
  out_ << "null";
  return *this;
}

JsonWriter& JsonWriter::open(char bracket) {
  before_value();
  out_ << bracket;
  has_items_.push_back(false);
  return *this;
}

JsonWriter& JsonWriter::close(char bracket) {
  const bool had_items = has_items_.back();
  has_items_.pop_back();
  if (had_items) newline();
  out_ << bracket;
  if (has_items_.empty()) out_ << '\n';
  return *this;
}

// Writes the separator a new item needs: nothing after a key, else a comma (unless first) and a fresh line.
void JsonWriter::before_value() {
  if (after_key_) {
    after_key_ = false;
    return;
  }
  if (has_items_.empty()) return;
  if (has_items_.back()) out_ << ',';
  has_items_.back() = true;
  newline();
}

void JsonWriter::newline() { out_ << '\n' << std::string(2 * has_items_.size(), ' '); }

}  // namespace segrefine::cli
