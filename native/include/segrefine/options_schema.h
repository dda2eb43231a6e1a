// The refine options as data: for each option of refine() its Python keyword, command-line flag, type, default,
// limits, allowed spellings and help, with access to its field of RefineOptions. The Python module (refine()'s
// keywords, refine_defaults(), options_schema()), the command line (its flags and --help) and validate() are built
// from this one table, so an option is added here once. Defaults stay the member initialisers of RefineOptions and
// its parts (read from a default-constructed RefineOptions); enum spellings stay in option_names.h.
#pragma once

#include <functional>
#include <map>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "segrefine/refine.h"

namespace segrefine {

enum class OptionType { Bool, Int, Number, Choice };

// An option's value; std::monostate is None (only where `nullable`). A Choice holds its spelling.
using OptionValue = std::variant<std::monostate, bool, int, double, std::string>;

struct OptionLimit {
  double value = 0;
  bool inclusive = true;
};

struct OptionSchema {
  std::string name;     // Python keyword: "band_rings"
  std::string flag;     // command-line flag: "--band"; empty where the command line does not set it
  std::string metavar;  // the flag's value in --help: "K"
  OptionType type = OptionType::Number;
  std::optional<OptionLimit> min, max;           // Int and Number; Numbers are also finite
  std::optional<OptionValue> automatic;          // the value that means "automatic" (0, -1 or None), if one does
  bool nullable = false;                         // None is a value (it then means automatic)
  std::vector<std::string> choices;              // Choice: the canonical spellings, in the order messages list them
  std::vector<std::string> spellings;            // Choice: every accepted spelling (the canonical ones and aliases)
  std::map<std::string, std::string> canonical;  // Choice: each accepted spelling -> the canonical one it names
  std::string help;                              // one line, without the default
  std::function<OptionValue(const RefineOptions&)> get;
  // `value` holds the option's type (None if nullable; a Choice one of `spellings`).
  std::function<void(RefineOptions&, const OptionValue&)> set;
};

// Every refine() option, in the order refine_defaults() and docs/options.md list them.
const std::vector<OptionSchema>& refine_options_schema();

// The default of `option`: its value in a default-constructed RefineOptions.
OptionValue option_default(const OptionSchema& option);

// What `option`'s value must satisfy, as messages say it after "<name> must ": "be at least 3", "lie in (0, 1]",
// "be finite and non-negative (0 = automatic)", "be -1 (automatic) or non-negative". Empty for Bool and Choice.
std::string option_requirement(const OptionSchema& option);

// A number as messages and --help print it: the shortest text that reads back as the same value ("0.3", "5").
std::string number_text(double value);

// Throws std::invalid_argument("<name> must <requirement>") for the first option, in table order, whose value in
// `options` lies outside its limits.
void validate(const RefineOptions& options);

}  // namespace segrefine
