// The refine options a command that runs a refinement as one of its steps accepts (segrefine cut): their --help
// lines and their parsing into RefineOptions. Absent options keep RefineOptions' defaults, so each default has its
// home in the core's option structs, not here.
#pragma once

#include <vector>

#include "cli_common.h"
#include "segrefine/refine.h"

namespace segrefine::cli {

// --criterion (concavity | constriction), --gamma, --balloon, --band, --reinit, --max-steps, --scheme, --time-step,
// --single-level-set, --keep-segments, --search-width, --fidelity. The colour criterion needs refine's colour files
// and stays with `segrefine refine`.
std::vector<OptionSpec> refine_option_specs();

// Throws std::invalid_argument naming the option for a bad value.
RefineOptions parse_refine_options(const ParsedArgs& args);

}  // namespace segrefine::cli
