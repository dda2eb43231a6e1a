#include "segrefine/options_schema.h"

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <type_traits>

#include "segrefine/option_names.h"

namespace segrefine {
namespace {

struct Limits {
  Limits(std::optional<OptionLimit> min = {}, std::optional<OptionLimit> max = {},
         std::optional<OptionValue> automatic = {})
      : min(min), max(max), automatic(std::move(automatic)) {}
  std::optional<OptionLimit> min, max;
  std::optional<OptionValue> automatic;
};

OptionLimit at_least(double value) { return {value, true}; }
OptionLimit at_most(double value) { return {value, true}; }

// A fidelity of 1 already keeps a boundary from crossing its whole tube (no move saves more than the whole weighted
// length); beyond 100 the fidelity's speed, stepped explicitly, outruns the Courant bound of the automatic step on
// irregular meshes (PSB 1, 282 and 341 diverge at 1000).
constexpr double kMaxFidelity = 100;

OptionSchema described(const char* name, const char* flag, const char* metavar, OptionType type, Limits limits,
                       std::string help) {
  OptionSchema o;
  o.name = name, o.flag = flag, o.metavar = metavar, o.type = type, o.help = std::move(help);
  o.min = limits.min, o.max = limits.max, o.automatic = limits.automatic;
  return o;
}

// An option on the field `access` reaches (a generic lambda returning a reference into RefineOptions); its type is
// the field's.
template <class Access>
OptionSchema field(const char* name, const char* flag, const char* metavar, Limits limits, std::string help,
                   Access access) {
  using T = std::decay_t<decltype(access(std::declval<RefineOptions&>()))>;
  const OptionType type = std::is_same_v<T, bool>  ? OptionType::Bool
                          : std::is_same_v<T, int> ? OptionType::Int
                                                   : OptionType::Number;
  OptionSchema o = described(name, flag, metavar, type, limits, std::move(help));
  o.get = [access](const RefineOptions& r) { return OptionValue(std::in_place_type<T>, access(r)); };
  o.set = [access](RefineOptions& r, const OptionValue& v) { access(r) = std::get<T>(v); };
  return o;
}

template <class Enum, class Access>
OptionSchema choice(const char* name, const char* flag, const char* metavar, std::string help,
                    const std::vector<OptionName<Enum>>& names, Access access) {
  OptionSchema o = described(name, flag, metavar, OptionType::Choice, {}, std::move(help));
  o.choices = canonical_names(names);
  for (const auto& n : names) {
    o.spellings.emplace_back(n.name);
    o.canonical[n.name] = option_name(names, n.value);
  }
  o.get = [&names, access](const RefineOptions& r) { return OptionValue(option_name(names, access(r))); };
  o.set = [&names, access](RefineOptions& r, const OptionValue& v) {
    access(r) = *parse_option_name(names, std::get<std::string>(v));
  };
  return o;
}

std::vector<OptionSchema> build_schema() {
  const OptionValue automatic_zero(0.0);
  std::vector<OptionSchema> s;
  s.push_back(choice(
      "criterion", "--criterion", "C",
      "what boundaries are attracted to (concavity: concave creases, the minima rule; colour: colour "
      "edges, needs colours; constriction: necks; custom: a given indicator, Python only)",
      criterion_names(), [](auto& o) -> auto& { return o.criterion; }));
  s.push_back(choice(
      "scheme", "--scheme", "S",
      "time stepping (explicit: clamped by the stability bound; semi_implicit: a sparse solve per "
      "step)",
      scheme_names(), [](auto& o) -> auto& { return o.flow.scheme; }));
  s.push_back(choice(
      "divergence", "", "",
      "discretisation of the curvature term (weak: P1 weak form, stable on any mesh; paper: Eq. 10, "
      "unstable on irregular meshes; reproduces the paper)",
      divergence_names(), [](auto& o) -> auto& { return o.flow.divergence; }));
  s.push_back(field(
      "band_rings", "--band", "K", {at_least(3)}, "narrow band around the curves, in rings",
      [](auto& o) -> auto& { return o.flow.band_rings; }));
  s.push_back(field(
      "reinit_interval", "--reinit", "K", {at_least(1)}, "steps between reinitialisations to signed distances",
      [](auto& o) -> auto& { return o.flow.reinit_interval; }));
  s.push_back(field(
      "max_steps", "--max-steps", "N", {at_least(0), {}, OptionValue(-1)},
      "step cap, a safety net converging runs do not reach (automatic: " + std::to_string(kAutomaticExplicitSteps) +
          " explicit, " + std::to_string(kAutomaticSemiImplicitSteps) +
          " semi-implicit, more when a balloon front or a constriction loop must travel); 0 = no flow",
      [](auto& o) -> auto& { return o.flow.max_steps; }));
  OptionSchema gamma = field(
      "gamma", "--gamma", "G", {at_least(0), {}, automatic_zero},
      "scale of Eq. 5 (concavity or colour indicator); automatic is scale-free",
      [](auto& o) -> auto& { return o.concavity.gamma; });
  // One scale for both indicators: only the criterion's own is used.
  gamma.set = [](RefineOptions& o, const OptionValue& v) { o.concavity.gamma = o.colour.gamma = std::get<double>(v); };
  s.push_back(gamma);
  s.push_back(field(
      "balloon", "--balloon", "NU", {},
      "balloon force nu: labelled segments grow into the unlabelled region at speed nu g (< 0: shrink)",
      [](auto& o) -> auto& { return o.flow.balloon; }));
  s.push_back(field(
      "time_step", "--time-step", "DT", {at_least(0), {}, automatic_zero},
      "time step; automatic: from the stability bound", [](auto& o) -> auto& { return o.flow.time_step; }));
  s.push_back(field(
      "explicit_stability", "", "", {OptionLimit{0, false}, OptionLimit{1, true}},
      "the automatic explicit step as a fraction of its stability bound",
      [](auto& o) -> auto& { return o.flow.explicit_stability; }));
  s.push_back(field(
      "convergence_tolerance", "", "", {at_least(0)},
      "converged when no crossing moved more than this many mean edge lengths over two periods",
      [](auto& o) -> auto& { return o.flow.convergence_tolerance; }));
  s.push_back(field(
      "single_level_set", "--single-level-set", "", {},
      "the paper's single U with alternating signs (two-colourable segmentations only)",
      [](auto& o) -> auto& { return o.single_level_set; }));
  s.push_back(field(
      "keep_segments", "--keep-segments", "", {}, "no segment gives up its last vertex (none vanishes)",
      [](auto& o) -> auto& { return o.flow.keep_segments; }));
  s.push_back(field(
      "search_width", "--search-width", "W", {at_least(0)},
      "half-width of the search tube around each boundary, fraction of sqrt(area of the smaller "
      "segment); 0 = no search (the paper's flow)",
      [](auto& o) -> auto& { return o.search.width; }));
  // None = automatic_fidelity(criterion).
  OptionSchema fidelity =
      described("fidelity", "--fidelity", "L", OptionType::Number, {at_least(0), at_most(kMaxFidelity), OptionValue()},
                "weight of the area moved, fraction of 1 / tube half-width; automatic: the "
                "criterion's (weaker for constriction)");
  fidelity.nullable = true;
  fidelity.get = [](const RefineOptions& o) {
    return o.search.fidelity ? OptionValue(*o.search.fidelity) : OptionValue();
  };
  fidelity.set = [](RefineOptions& o, const OptionValue& v) {
    o.search.fidelity = std::holds_alternative<double>(v) ? std::optional<double>(std::get<double>(v)) : std::nullopt;
  };
  s.push_back(fidelity);
  s.push_back(field(
      "vanishing_depth", "--vanishing-depth", "D", {at_least(0)},
      "a segment no deeper than this fraction of sqrt(mesh area) (or 3 mean edge lengths, the larger) may vanish; "
      "deeper ones keep a core",
      [](auto& o) -> auto& { return o.search.vanishing_depth; }));
  s.push_back(choice(
      "colour_measure", "--colour-measure", "M",
      "colour feature (hue: the paper's, chroma-weighted; lab: full CIE Lab)", colour_measure_names(),
      [](auto& o) -> auto& { return o.colour.measure; }));
  return s;
}

std::optional<double> numeric(const OptionValue& v) {
  if (const int* i = std::get_if<int>(&v)) return *i;
  if (const double* d = std::get_if<double>(&v)) return *d;
  return std::nullopt;
}

bool within_limits(const OptionSchema& o, const OptionValue& value) {
  const std::optional<double> x = numeric(value);
  if (!x) return true;  // None, where nullable
  if (o.automatic && numeric(*o.automatic) == x) return true;
  if (!std::isfinite(*x)) return false;
  if (o.min && !(o.min->inclusive ? *x >= o.min->value : *x > o.min->value)) return false;
  return !o.max || (o.max->inclusive ? *x <= o.max->value : *x < o.max->value);
}

}  // namespace

const std::vector<OptionSchema>& refine_options_schema() {
  static const std::vector<OptionSchema> schema = build_schema();
  return schema;
}

OptionValue option_default(const OptionSchema& option) { return option.get(RefineOptions()); }

std::string number_text(double value) {
  std::ostringstream text;
  text << value;
  return text.str();
}

std::string option_requirement(const OptionSchema& o) {
  if (o.type != OptionType::Int && o.type != OptionType::Number) return "";
  const bool finite = o.type == OptionType::Number;
  if (o.min && o.max)
    return std::string("lie in ") + (o.min->inclusive ? "[" : "(") + number_text(o.min->value) + ", " +
           number_text(o.max->value) + (o.max->inclusive ? "]" : ")");
  if (!o.min) return finite ? "be finite" : "";
  const std::string range = o.min->value == 0 && o.min->inclusive
                                ? (finite ? "finite and non-negative" : "non-negative")
                                : (o.min->inclusive ? "at least " : "greater than ") + number_text(o.min->value);
  const std::optional<double> automatic = o.automatic ? numeric(*o.automatic) : std::nullopt;
  if (!automatic) return "be " + range;
  // An automatic value outside the range is an alternative to it; inside, a note.
  if (*automatic < o.min->value) return "be " + number_text(*automatic) + " (automatic) or " + range;
  return "be " + range + " (" + number_text(*automatic) + " = automatic)";
}

void validate(const RefineOptions& options) {
  for (const OptionSchema& o : refine_options_schema())
    if (!within_limits(o, o.get(options))) throw std::invalid_argument(o.name + " must " + option_requirement(o));
}

}  // namespace segrefine
