// refine()'s keyword options, read from the core's options schema (options_schema.h): their parsing, their defaults
// and the schema itself as Python data.
#pragma once

#include <pybind11/pybind11.h>

#include <string>

#include "segrefine/refine.h"

namespace segrefine::python {

// Options from refine()'s keywords, validated against the schema's limits; the inputs beside them (vertex_colours,
// corner_colours, indicator, progress) go to `inputs`, None where not given. Unknown keywords, wrong types and
// values out of range raise ValueError naming the keyword.
RefineOptions parse_refine_keywords(const pybind11::kwargs& kwargs, pybind11::dict& inputs);

// "criterion='concavity', scheme='explicit', ...": the defaults as refine()'s docstring lists them.
std::string refine_defaults_text();

}  // namespace segrefine::python
