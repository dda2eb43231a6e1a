// The spellings of the refine options' enum values: each name is written here once, and the options schema
// (options_schema.h) gives them to the Python module, the command line and (through the module) the add-on.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "segrefine/refine.h"

namespace segrefine {

template <class Enum>
struct OptionName {
  Enum value;
  const char* name;
};

// Canonical names first, in the order messages list them; later entries with the same value are accepted aliases.
inline const std::vector<OptionName<Criterion>>& criterion_names() {
  static const std::vector<OptionName<Criterion>> names = {{Criterion::Concavity, "concavity"},
                                                           {Criterion::Colour, "colour"},
                                                           {Criterion::Constriction, "constriction"},
                                                           {Criterion::Custom, "custom"},
                                                           {Criterion::Colour, "color"}};
  return names;
}

inline const std::vector<OptionName<Scheme>>& scheme_names() {
  static const std::vector<OptionName<Scheme>> names = {
      {Scheme::SemiImplicit, "semi_implicit"}, {Scheme::Explicit, "explicit"}, {Scheme::SemiImplicit, "semi-implicit"}};
  return names;
}

inline const std::vector<OptionName<Divergence>>& divergence_names() {
  static const std::vector<OptionName<Divergence>> names = {{Divergence::Weak, "weak"}, {Divergence::Paper, "paper"}};
  return names;
}

inline const std::vector<OptionName<ColourMeasure>>& colour_measure_names() {
  static const std::vector<OptionName<ColourMeasure>> names = {{ColourMeasure::Hue, "hue"},
                                                               {ColourMeasure::Lab, "lab"}};
  return names;
}

// The canonical name of `value`.
template <class Enum>
std::string option_name(const std::vector<OptionName<Enum>>& names, Enum value) {
  for (const auto& n : names)
    if (n.value == value) return n.name;
  return "?";
}

// The value named `text` (a canonical name or an alias), or nothing.
template <class Enum>
std::optional<Enum> parse_option_name(const std::vector<OptionName<Enum>>& names, const std::string& text) {
  for (const auto& n : names)
    if (text == n.name) return n.value;
  return std::nullopt;
}

// The canonical names, without aliases, in table order.
template <class Enum>
std::vector<std::string> canonical_names(const std::vector<OptionName<Enum>>& names) {
  std::vector<std::string> out;
  std::vector<Enum> seen;
  for (const auto& n : names) {
    bool known = false;
    for (Enum s : seen) known = known || s == n.value;
    if (known) continue;
    seen.push_back(n.value);
    out.emplace_back(n.name);
  }
  return out;
}

// "a, b or c" (each name wrapped in `quote`): the alternatives as error messages list them.
inline std::string join_alternatives(const std::vector<std::string>& names, const std::string& quote = "") {
  std::string out;
  for (size_t i = 0; i < names.size(); ++i) {
    if (i > 0) out += i + 1 == names.size() ? " or " : ", ";
    out += quote + names[i] + quote;
  }
  return out;
}

}  // namespace segrefine
