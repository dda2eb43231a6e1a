#include "bind_options.h"

#include <pybind11/stl.h>

#include <type_traits>
#include <vector>

#include "segrefine/option_names.h"
#include "segrefine/options_schema.h"

namespace py = pybind11;

namespace segrefine::python {
namespace {

// refine()'s inputs beside the options (per-vertex data and the callback); None by default.
constexpr const char* kRefineInputs[] = {"vertex_colours", "corner_colours", "indicator", "progress"};

// The Python type name of `value`, for messages.
std::string type_name(const py::handle& value) { return Py_TYPE(value.ptr())->tp_name; }

// `value` as T, or std::invalid_argument naming the option (bools are not numbers here).
template <class T>
T cast_option(const std::string& name, const py::handle& value) {
  py::detail::make_caster<T> caster;
  const bool is_bool = PyBool_Check(value.ptr());
  bool loaded = false;
  if constexpr (std::is_same_v<T, bool>)
    loaded = caster.load(value, false);  // True/False or numpy.bool_ only
  else
    loaded = !is_bool && caster.load(value, true);
  if (!loaded) {
    const char* expected = std::is_same_v<T, bool>       ? "True or False"
                           : std::is_integral_v<T>       ? "an integer"
                           : std::is_floating_point_v<T> ? "a number"
                                                         : "a string";
    throw std::invalid_argument(name + " must be " + expected + ", got " + type_name(value) + " " +
                                py::repr(value).cast<std::string>());
  }
  return py::detail::cast_op<T>(std::move(caster));
}

// `value` as the schema's type of `option`.
OptionValue keyword_value(const OptionSchema& option, const py::handle& value) {
  if (option.nullable && value.is_none()) return {};
  switch (option.type) {
    case OptionType::Bool:
      return cast_option<bool>(option.name, value);
    case OptionType::Int:
      return cast_option<int>(option.name, value);
    case OptionType::Number:
      return cast_option<double>(option.name, value);
    case OptionType::Choice:
      break;
  }
  const auto text = cast_option<std::string>(option.name, value);
  for (const std::string& spelling : option.spellings)
    if (text == spelling) return text;
  throw std::invalid_argument(option.name + " must be " + join_alternatives(option.choices, "'") + ", got '" + text +
                              "'");
}

py::object to_python(const OptionValue& value) {
  return std::visit(
      [](const auto& v) -> py::object {
        if constexpr (std::is_same_v<std::decay_t<decltype(v)>, std::monostate>)
          return py::none();
        else
          return py::cast(v);
      },
      value);
}

py::dict refine_defaults() {
  py::dict out;
  for (const OptionSchema& o : refine_options_schema()) out[o.name.c_str()] = to_python(option_default(o));
  return out;
}

const char* python_type(OptionType type) {
  switch (type) {
    case OptionType::Bool:
      return "bool";
    case OptionType::Int:
      return "int";
    case OptionType::Number:
      return "float";
    case OptionType::Choice:
      break;
  }
  return "str";
}

py::list options_schema() {
  py::list out;
  for (const OptionSchema& o : refine_options_schema()) {
    py::dict d;
    d["name"] = o.name;
    d["type"] = python_type(o.type);
    d["default"] = to_python(option_default(o));
    d["min"] = o.min ? py::cast(o.min->value) : py::none();
    d["min_inclusive"] = o.min ? py::cast(o.min->inclusive) : py::none();
    d["max"] = o.max ? py::cast(o.max->value) : py::none();
    d["max_inclusive"] = o.max ? py::cast(o.max->inclusive) : py::none();
    d["automatic"] = o.automatic ? to_python(*o.automatic) : py::none();
    d["nullable"] = o.nullable;
    d["allowed"] = o.type == OptionType::Choice ? py::cast(o.choices) : py::none();
    d["spellings"] = o.type == OptionType::Choice ? py::cast(o.spellings) : py::none();
    d["canonical"] = o.type == OptionType::Choice ? py::cast(o.canonical) : py::none();
    d["requirement"] = option_requirement(o);
    d["flag"] = o.flag.empty() ? py::none() : py::cast(o.flag);
    d["help"] = o.help;
    out.append(d);
  }
  return out;
}

std::string known_keywords() {
  std::string out;
  for (const OptionSchema& o : refine_options_schema()) out += (out.empty() ? "" : ", ") + o.name;
  for (const char* name : kRefineInputs) out += std::string(", ") + name;
  return out;
}

}  // namespace

RefineOptions parse_refine_keywords(const py::kwargs& kwargs, py::dict& inputs) {
  RefineOptions options;
  for (const auto& [key, value] : kwargs) {
    const std::string name = py::str(key);
    bool known = false;
    for (const OptionSchema& o : refine_options_schema())
      if (name == o.name) {
        o.set(options, keyword_value(o, value));
        known = true;
      }
    for (const char* input : kRefineInputs)
      if (name == input) {
        inputs[input] = value;
        known = true;
      }
    if (!known)
      throw std::invalid_argument("refine() has no option '" + name + "' (its options: " + known_keywords() + ")");
  }
  for (const char* input : kRefineInputs)
    if (!inputs.contains(input)) inputs[input] = py::none();
  return options;
}

std::string refine_defaults_text() {
  std::string out;
  for (const auto& [key, value] : refine_defaults())
    out += (out.empty() ? "" : ", ") + py::str(key).cast<std::string>() + "=" + py::repr(value).cast<std::string>();
  return out;
}

void bind_options(py::module_& m) {
  m.def("refine_defaults", &refine_defaults,
        "The default of every refine() option, from a default-constructed RefineOptions: {keyword: value}. The "
        "command line and the Blender add-on take their defaults from the same place.");
  m.def("options_schema", &options_schema,
        "Every refine() option as the core defines it, in refine_defaults()' order: a list of dicts with name, type "
        "('bool', 'int', 'float' or 'str'), default, min and max (None when unbounded) with min_inclusive and "
        "max_inclusive, automatic (the value meaning automatic, or None), nullable (None accepted), allowed (the "
        "canonical spellings of a 'str' option), spellings (every accepted one), canonical (each spelling -> the "
        "canonical one it names), requirement (what refine()'s "
        "ValueError says a value must satisfy), flag (the command line's, or None) and help.");
}

}  // namespace segrefine::python
