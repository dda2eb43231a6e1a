// The refine options of the commands that run a refinement (segrefine refine, segrefine cut): their --help lines and
// their parsing into RefineOptions. Absent options keep RefineOptions' defaults, and --help prints those defaults,
// so each default has its home in the core's option structs, not here; enum spellings come from option_names.h.
#pragma once

#include <vector>

#include "cli_common.h"
#include "segrefine/refine.h"

namespace segrefine::cli {

// --criterion (concavity | colour | constriction), --colours, --corner-colours, --colour-measure, --gamma, --balloon,
// --band, --reinit, --max-steps, --scheme, --time-step, --single-level-set, --keep-segments, --search-width,
// --fidelity.
std::vector<OptionSpec> refine_option_specs();

// V, F: the mesh the options are for (the colour files have a row per vertex or per face corner). Throws
// std::invalid_argument naming the option for a bad value.
RefineOptions parse_refine_options(const ParsedArgs& args, const Vertices& V, const Faces& F);

}  // namespace segrefine::cli
