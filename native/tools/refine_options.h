// The refine options of the commands that run a refinement (segrefine refine, segrefine cut): their --help lines and
// their parsing into RefineOptions, both from the core's options schema (options_schema.h): each flag, default,
// limit and spelling is defined there. Absent options keep RefineOptions' defaults.
#pragma once

#include <vector>

#include "cli_common.h"
#include "segrefine/refine.h"

namespace segrefine::cli {

// The schema's options that have a flag, then --colours FILE and --corner-colours.
std::vector<OptionSpec> refine_option_specs();

// V, F: the mesh the options are for (the colour files have a row per vertex or per face corner). Throws
// std::invalid_argument naming the flag for a value of the wrong type or an unknown spelling; refine() checks the
// limits (validate(), options_schema.h).
RefineOptions parse_refine_options(const ParsedArgs& args, const Vertices& V, const Faces& F);

}  // namespace segrefine::cli
