#include "refine_options.h"

#include <cstdlib>
#include <fstream>
#include <iterator>
#include <sstream>
#include <stdexcept>

#include "segrefine/option_names.h"

namespace segrefine::cli {
namespace {

// A default as --help prints it: the shortest text that reads back as the same number ("0.3", not "0.300000").
std::string default_text(double value) {
  std::ostringstream text;
  text << value;
  return text.str();
}
std::string default_text(int value) { return std::to_string(value); }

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

template <class Enum>
std::vector<std::string> cli_names(const std::vector<OptionName<Enum>>& names, std::optional<Enum> skip = {}) {
  std::vector<std::string> out;
  for (const std::string& name : canonical_names(names))
    if (!skip || parse_option_name(names, name) != skip) out.push_back(dashed(name));
  return out;
}

// "a (default) | b | c".
template <class Enum>
std::string choices_help(const std::vector<OptionName<Enum>>& names, Enum fallback, std::optional<Enum> skip = {}) {
  const std::string chosen = dashed(option_name(names, fallback));
  std::string out;
  for (const std::string& name : cli_names(names, skip))
    out += (out.empty() ? "" : " | ") + name + (name == chosen ? " (default)" : "");
  return out;
}

// The value of `option` among `names` (dashes or underscores), or std::invalid_argument listing the choices.
template <class Enum>
Enum parse_choice(const ParsedArgs& args, const char* option, const std::vector<OptionName<Enum>>& names, Enum fallback,
                  std::optional<Enum> skip = {}) {
  if (!args.has(option)) return fallback;
  const std::string text = args.value(option);
  auto value = parse_option_name(names, text);
  if (!value) value = parse_option_name(names, underscored(text));
  if (!value || value == skip)
    throw std::invalid_argument(std::string(option) + ": " + join_alternatives(cli_names(names, skip)) + ", got '" +
                                text + "'");
  return *value;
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
  const RefineOptions d;
  const auto automatic = [](double value) { return value == 0 ? std::string("0 (automatic)") : default_text(value); };
  return {
      // Custom needs an indicator per vertex, which only the Python module takes.
      {"--criterion", "C", 1, false, choices_help(criterion_names(), d.criterion, {Criterion::Custom})},
      {"--colours", "FILE", 1, false, "for --criterion colour: one 'r g b' line (sRGB 0-1) per vertex"},
      {"--corner-colours", "", 0, false, "the --colours file has one line per face corner (3 per face)"},
      {"--colour-measure", "M", 1, false, choices_help(colour_measure_names(), d.colour.measure)},
      {"--gamma", "G", 1, false, "scale of Eq. 5, default " + automatic(d.concavity.gamma)},
      {"--balloon", "NU", 1, false,
       "balloon force nu (Section 7.1), > 0 grows segments, default " + default_text(d.flow.balloon)},
      {"--band", "K", 1, false, "narrow band in rings, default " + default_text(d.flow.band_rings)},
      {"--reinit", "K", 1, false, "reinitialise every K steps, default " + default_text(d.flow.reinit_interval)},
      {"--max-steps", "N", 1, false,
       "step cap (a safety net), default " + default_text(d.flow.max_steps) + " = automatic (" +
           std::to_string(kAutomaticExplicitSteps) + " explicit, " + std::to_string(kAutomaticSemiImplicitSteps) +
           " semi-implicit); 0 = no flow"},
      {"--scheme", "S", 1, false, choices_help(scheme_names(), d.flow.scheme)},
      {"--time-step", "DT", 1, false, "time step, default " + automatic(d.flow.time_step)},
      {"--single-level-set", "", 0, false, "the paper's single U (two-colourable segmentations only)"},
      {"--keep-segments", "", 0, false, "no segment vanishes (each keeps at least one vertex)"},
      {"--search-width", "W", 1, false,
       "tube half-width around each boundary, fraction of sqrt(smaller segment's area), default " +
           default_text(d.search.width) + " (0 = none)"},
      {"--fidelity", "L", 1, false,
       "weight of the area moved, fraction of 1 / tube half-width, default " +
           (d.search.fidelity ? default_text(*d.search.fidelity) : std::string("automatic (weaker for constriction)"))},
  };
}

RefineOptions parse_refine_options(const ParsedArgs& args, const Vertices& V, const Faces& F) {
  RefineOptions options;
  auto set_int = [&](const char* name, int& target) {
    if (args.has(name)) target = parse_int(name, args.value(name));
  };
  auto set_double = [&](const char* name, double& target) {
    if (args.has(name)) target = parse_double(name, args.value(name));
  };
  options.criterion = parse_choice(args, "--criterion", criterion_names(), options.criterion, {Criterion::Custom});
  if (options.criterion == Criterion::Colour && !args.has("--colours"))
    throw std::invalid_argument("--criterion colour needs --colours FILE");
  options.colour.measure = parse_choice(args, "--colour-measure", colour_measure_names(), options.colour.measure);
  if (args.has("--colours")) {
    if (options.criterion != Criterion::Colour) throw std::invalid_argument("--colours needs --criterion colour");
    const bool corners = args.has("--corner-colours");
    const Colours colours =
        read_colours(args.value("--colours"), corners ? 3 * F.rows() : V.rows(), corners ? "face corners" : "vertices");
    options.vertex_colours = corners ? corner_to_vertex_colours(F, V, colours, static_cast<int>(V.rows())) : colours;
  }
  // One scale for both indicators: only the criterion's own is used.
  set_double("--gamma", options.concavity.gamma);
  options.colour.gamma = options.concavity.gamma;
  set_double("--balloon", options.flow.balloon);
  set_int("--band", options.flow.band_rings);
  set_int("--reinit", options.flow.reinit_interval);
  set_int("--max-steps", options.flow.max_steps);
  set_double("--time-step", options.flow.time_step);
  options.flow.scheme = parse_choice(args, "--scheme", scheme_names(), options.flow.scheme);
  if (args.has("--single-level-set")) options.single_level_set = true;
  if (args.has("--keep-segments")) options.flow.keep_segments = true;
  set_double("--search-width", options.search.width);
  // Assigned, not through set_double: an unset fidelity may mean "automatic" in the core.
  if (args.has("--fidelity")) options.search.fidelity = parse_double("--fidelity", args.value("--fidelity"));
  return options;
}

}  // namespace segrefine::cli
