#include "refine_options.h"

#include <stdexcept>

namespace segrefine::cli {

std::vector<OptionSpec> refine_option_specs() {
  return {
      {"--criterion", "C", 1, false, "concavity (default) | constriction"},
      {"--gamma", "G", 1, false, "scale of Eq. 5, default automatic"},
      {"--balloon", "NU", 1, false, "balloon force nu (Section 7.1), > 0 grows segments"},
      {"--band", "K", 1, false, "narrow band in rings"},
      {"--reinit", "K", 1, false, "reinitialise every K steps"},
      {"--max-steps", "N", 1, false, "step cap (a safety net), default automatic"},
      {"--scheme", "S", 1, false, "explicit (default) | semi-implicit"},
      {"--time-step", "DT", 1, false, "time step, default automatic"},
      {"--single-level-set", "", 0, false, "the paper's single U (two-colourable segmentations only)"},
      {"--keep-segments", "", 0, false, "no segment vanishes (each keeps at least one vertex)"},
      {"--search-width", "W", 1, false, "tube half-width around each boundary, fraction of sqrt(segment area)"},
      {"--fidelity", "L", 1, false, "weight of the area moved, fraction of 1 / tube half-width"},
  };
}

RefineOptions parse_refine_options(const ParsedArgs& args) {
  RefineOptions options;
  auto set_int = [&](const char* name, int& target) {
    if (args.has(name)) target = parse_int(name, args.value(name));
  };
  auto set_double = [&](const char* name, double& target) {
    if (args.has(name)) target = parse_double(name, args.value(name));
  };
  const std::string criterion = args.value("--criterion", "concavity");
  if (criterion == "concavity")
    options.criterion = Criterion::Concavity;
  else if (criterion == "constriction")
    options.criterion = Criterion::Constriction;
  else
    throw std::invalid_argument("--criterion: concavity or constriction, got '" + criterion + "'");
  set_double("--gamma", options.concavity.gamma);
  set_double("--balloon", options.flow.balloon);
  set_int("--band", options.flow.band_rings);
  set_int("--reinit", options.flow.reinit_interval);
  set_int("--max-steps", options.flow.max_steps);
  set_double("--time-step", options.flow.time_step);
  if (args.has("--scheme")) {
    const std::string scheme = args.value("--scheme");
    if (scheme != "semi-implicit" && scheme != "explicit")
      throw std::invalid_argument("--scheme: semi-implicit or explicit, got '" + scheme + "'");
    options.flow.scheme = scheme == "explicit" ? Scheme::Explicit : Scheme::SemiImplicit;
  }
  options.single_level_set = args.has("--single-level-set");
  options.flow.keep_segments = args.has("--keep-segments");
  set_double("--search-width", options.search.width);
  // Assigned, not through set_double: an unset fidelity may mean "automatic" in the core.
  if (args.has("--fidelity")) options.search.fidelity = parse_double("--fidelity", args.value("--fidelity"));
  return options;
}

}  // namespace segrefine::cli
