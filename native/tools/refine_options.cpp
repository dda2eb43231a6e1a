#include "refine_options.h"

#include <cstdlib>
#include <fstream>
#include <iterator>
#include <sstream>
#include <stdexcept>

#include "segrefine/option_names.h"
#include "segrefine/options_schema.h"

namespace segrefine::cli {
namespace {

// Command-line spellings use dashes where Python's use underscores ("semi-implicit").
std::string dashed(std::string name) {
  for (char& c : name)
    if (c == '_') c = '-';
  return name;
}

std::string underscored(std::string name) {
  for (char& c : name)
    if (c == '-') c = '_';
  return name;
}

// The canonical spelling of the choice `spelling` names.
std::string canonical(const OptionSchema& o, const std::string& spelling) {
  RefineOptions probe;
  o.set(probe, spelling);
  return std::get<std::string>(o.get(probe));
}

// Custom needs an indicator per vertex, which only the Python module takes.
bool python_only(const OptionSchema& o, const std::string& canonical_name) {
  return o.name == "criterion" && parse_option_name(criterion_names(), canonical_name) == Criterion::Custom;
}

std::vector<std::string> cli_choices(const OptionSchema& o) {
  std::vector<std::string> out;
  for (const std::string& name : o.choices)
    if (!python_only(o, name)) out.push_back(dashed(name));
  return out;
}

std::string default_text(const OptionSchema& o) {
  const OptionValue value = option_default(o);
  if (std::holds_alternative<std::monostate>(value)) return "automatic";
  const double number = std::holds_alternative<int>(value) ? std::get<int>(value) : std::get<double>(value);
  return number_text(number) + (o.automatic == value ? " (automatic)" : "");
}

// The --help line: the schema's help, then the choices ("a (default) | b") or the limits and the default.
std::string help_line(const OptionSchema& o) {
  if (o.type == OptionType::Bool) return o.help;
  if (o.type == OptionType::Choice) {
    const std::string chosen = dashed(std::get<std::string>(option_default(o)));
    std::string out;
    for (const std::string& name : cli_choices(o))
      out += (out.empty() ? "" : " | ") + name + (name == chosen ? " (default)" : "");
    return o.help + ": " + out;
  }
  return o.help + "; must " + option_requirement(o) + "; default " + default_text(o);
}

// The value of o's flag, as the schema's type; errors name the flag.
OptionValue flag_value(const OptionSchema& o, const ParsedArgs& args) {
  const std::string text = args.value(o.flag);
  switch (o.type) {
    case OptionType::Bool:
      return true;
    case OptionType::Int:
      return parse_int(o.flag, text);
    case OptionType::Number:
      return parse_double(o.flag, text);
    case OptionType::Choice:
      break;
  }
  for (const std::string& spelling : {text, underscored(text)})
    for (const std::string& accepted : o.spellings)
      if (spelling == accepted && !python_only(o, canonical(o, spelling))) return spelling;
  throw std::invalid_argument(o.flag + ": " + join_alternatives(cli_choices(o)) + ", got '" + text + "'");
}

// One "r g b" line per vertex (or per face corner), sRGB in [0, 1].
Colours read_colours(const std::string& path, Eigen::Index expected, const char* per) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument(path + ": cannot open the colour file");
  std::vector<Vec3> rows;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    // strtod, not operator>>, so that "nan" and "inf" are read and then rejected as out of range.
    std::istringstream fields(line);
    std::vector<std::string> tokens{std::istream_iterator<std::string>(fields), std::istream_iterator<std::string>()};
    Vec3 c;
    bool numbers = tokens.size() == 3;
    for (size_t k = 0; numbers && k < 3; ++k) {
      char* end = nullptr;
      c(k) = std::strtod(tokens[k].c_str(), &end);
      numbers = end && *end == '\0';
    }
    if (!numbers) throw std::invalid_argument(path + ":" + std::to_string(number) + ": expected three numbers 'r g b'");
    for (int k = 0; k < 3; ++k)
      if (!(c(k) >= 0 && c(k) <= 1))
        throw std::invalid_argument(path + ":" + std::to_string(number) + ": colour values must lie in [0, 1]");
    rows.push_back(c);
  }
  if (static_cast<Eigen::Index>(rows.size()) != expected)
    throw std::invalid_argument(path + ": " + std::to_string(rows.size()) + " colours for " + std::to_string(expected) +
                                " " + per);
  Colours colours(expected, 3);
  for (size_t i = 0; i < rows.size(); ++i) colours.row(i) = rows[i];
  return colours;
}

}  // namespace

std::vector<OptionSpec> refine_option_specs() {
  std::vector<OptionSpec> specs;
  for (const OptionSchema& o : refine_options_schema())
    if (!o.flag.empty()) specs.push_back({o.flag, o.metavar, o.type == OptionType::Bool ? 0 : 1, false, help_line(o)});
  specs.push_back({"--colours", "FILE", 1, false, "for --criterion colour: one 'r g b' line (sRGB 0-1) per vertex"});
  specs.push_back({"--corner-colours", "", 0, false, "the --colours file has one line per face corner (3 per face)"});
  return specs;
}

RefineOptions parse_refine_options(const ParsedArgs& args, const Vertices& V, const Faces& F) {
  RefineOptions options;
  for (const OptionSchema& o : refine_options_schema())
    if (!o.flag.empty() && args.has(o.flag)) o.set(options, flag_value(o, args));
  if (options.criterion == Criterion::Colour && !args.has("--colours"))
    throw std::invalid_argument("--criterion colour needs --colours FILE");
  if (args.has("--colours")) {
    if (options.criterion != Criterion::Colour) throw std::invalid_argument("--colours needs --criterion colour");
    const bool corners = args.has("--corner-colours");
    const Colours colours =
        read_colours(args.value("--colours"), corners ? 3 * F.rows() : V.rows(), corners ? "face corners" : "vertices");
    options.vertex_colours = corners ? corner_to_vertex_colours(F, V, colours, static_cast<int>(V.rows())) : colours;
  }
  return options;
}

}  // namespace segrefine::cli
