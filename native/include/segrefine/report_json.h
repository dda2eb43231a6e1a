// The refine report as JSON text: the one serialisation of RefineReport. The command line writes it (--report) and
// the Python module parses it into refine()['report'], so the file and the dict hold the same keys and values.
#pragma once

#include <string>

#include "segrefine/refine.h"

namespace segrefine {

// An object with two-space indentation and a final newline. CPU seconds are under "seconds" (they alone differ
// between two runs of the same input); "junctions" counts result.curves' junctions. Non-finite numbers are null.
std::string report_json(const RefineResult& result);

}  // namespace segrefine
