// refine()'s keyword options, read from the core's options schema (options_schema.h): their parsing, their defaults
// and the schema itself as Python data.
#pragma once

#include <pybind11/pybind11.h>

#include <string>

#include "segrefine/refine.h"

namespace segrefine::python {

// Options from refine()'s keywords; the inputs beside them (vertex_colours, corner_colours, indicator, progress) go
// to `inputs`, None where not given. Unknown keywords and wrong types raise ValueError naming the keyword; refine()
// checks the limits (validate(), options_schema.h).
RefineOptions parse_refine_keywords(const pybind11::kwargs& kwargs, pybind11::dict& inputs);

// "criterion='concavity', scheme='explicit', ...": the defaults as refine()'s docstring lists them.
std::string refine_defaults_text();

}  // namespace segrefine::python
