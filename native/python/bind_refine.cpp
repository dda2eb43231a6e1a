#include <pybind11/functional.h>
#include <pybind11/stl.h>

#include <functional>
#include <string>
#include <type_traits>
#include <vector>

#include "convert.h"
#include "segrefine/colour.h"
#include "segrefine/option_names.h"
#include "segrefine/refine.h"

namespace py = pybind11;

namespace segrefine::python {
namespace {

py::dict curve_to_dict(const Curve& c) {
  const auto k = static_cast<py::ssize_t>(c.points.size());
  py::array_t<double> points({k, py::ssize_t(3)}), barycentric({k, py::ssize_t(3)});
  py::array_t<std::int32_t> faces(k), edges(k);
  py::array_t<double> edge_t(k);
  for (py::ssize_t i = 0; i < k; ++i) {
    const CurvePoint& p = c.points[i];
    for (int j = 0; j < 3; ++j) {
      points.mutable_at(i, j) = p.xyz(j);
      barycentric.mutable_at(i, j) = p.barycentric(j);
    }
    faces.mutable_at(i) = p.face;
    edges.mutable_at(i) = p.edge;
    edge_t.mutable_at(i) = p.edge_t;
  }
  py::dict d;
  d["points"] = points;
  d["faces"] = faces;
  d["barycentric"] = barycentric;
  d["edges"] = edges;
  d["edge_t"] = edge_t;
  d["closed"] = c.closed;
  d["length"] = curve_length(c);  // e.g. a constriction's perimeter
  Vec3 centroid = Vec3::Zero();
  for (const auto& p : c.points) centroid += p.xyz;
  d["centroid"] = std::vector<double>{centroid(0) / k, centroid(1) / k, centroid(2) / k};
  d["segments"] = py::make_tuple(c.label_a, c.label_b);
  return d;
}

py::list curves_to_list(const ZeroLevelSet& z) {
  py::list out;
  for (const auto& c : z.curves) out.append(curve_to_dict(c));
  return out;
}

// Colours as an (rows, 3) float array; corner colours may also come as (m, 3, 3).
Colours to_colours(const py::object& object, const char* name, py::ssize_t rows) {
  auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(object);
  if (!a || a.size() != rows * 3 || a.shape(a.ndim() - 1) != 3)
    throw std::invalid_argument(std::string(name) + " must be a float array with " + std::to_string(rows) +
                                " RGB rows");
  Colours out(rows, 3);
  std::copy(a.data(), a.data() + a.size(), out.data());
  return out;
}

py::array_t<std::int32_t> to_numpy(const IntVector& v) {
  py::array_t<std::int32_t> a(v.size());
  std::copy(v.data(), v.data() + v.size(), a.mutable_data());
  return a;
}

py::dict report_to_dict(const RefineReport& r) {
  py::dict d;
  d["steps"] = r.steps;
  d["converged"] = r.converged;
  d["reason"] = r.reason;
  d["seconds"] = py::dict(py::arg("precompute") = r.seconds_precompute, py::arg("flow") = r.seconds_flow,
                          py::arg("output") = r.seconds_output, py::arg("search") = r.seconds_search,
                          py::arg("steps") = r.seconds_steps, py::arg("reinitialise") = r.seconds_reinitialise,
                          py::arg("periods") = r.seconds_periods, py::arg("bare_product") = r.seconds_bare_product,
                          py::arg("total") = r.seconds_precompute + r.seconds_flow + r.seconds_output);
  d["band_size"] = r.band_size;
  d["max_band_size"] = r.max_band_size;
  d["reinitialisations"] = r.reinitialisations;
  d["band_rebuilds"] = r.band_rebuilds;
  d["mass_scaled_vertices"] = r.mass_scaled_vertices;
  d["max_steps"] = r.max_steps;
  d["solver_iterations"] = r.solver_iterations;
  d["solver_retries"] = r.solver_retries;
  d["time_step"] = r.time_step;
  d["gamma"] = r.gamma;
  d["mean_edge_length"] = r.mean_edge_length;
  d["curve_count"] = r.curve_count;
  d["curve_length"] = r.curve_length;
  d["search"] = py::dict(py::arg("tubes") = r.search_tubes, py::arg("faces_changed") = r.search_faces_changed,
                         py::arg("sweeps") = r.search_sweeps, py::arg("fidelity") = r.fidelity);
  d["energy_before"] = r.energy_before;
  d["energy_after"] = r.energy_after;
  d["energy_history"] = r.energy_history;
  d["fit_kinds"] =
      py::dict(py::arg("quadratic") = r.fit_kind_counts[0], py::arg("quadratic_two_ring") = r.fit_kind_counts[1],
               py::arg("linear") = r.fit_kind_counts[2], py::arg("linear_two_ring") = r.fit_kind_counts[3]);
  py::list events;
  for (const auto& e : r.events)
    events.append(py::dict(py::arg("kind") = e.kind, py::arg("label") = e.label, py::arg("step") = e.step,
                           py::arg("components_before") = e.components_before,
                           py::arg("components_after") = e.components_after));
  d["events"] = events;
  return d;
}

// ---- refine()'s keyword options: one table, read for the defaults (refine_defaults()) and for parsing.

// The Python type name of `value`, for messages.
std::string type_name(const py::handle& value) { return Py_TYPE(value.ptr())->tp_name; }

// `value` as T, or std::invalid_argument naming the option (bools are not numbers here).
template <class T>
T cast_option(const char* name, const py::handle& value) {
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
    throw std::invalid_argument(std::string(name) + " must be " + expected + ", got " + type_name(value) + " " +
                                py::repr(value).cast<std::string>());
  }
  return py::detail::cast_op<T>(std::move(caster));
}

struct Keyword {
  const char* name;
  std::function<py::object(const RefineOptions&)> get;         // the option's value, as Python sees it
  std::function<void(RefineOptions&, const py::handle&)> set;  // checks the type; the core checks the range
};

// A field of RefineOptions, reached by `access` (a generic lambda returning a reference to it).
template <class Access>
Keyword field_at(const char* name, Access access) {
  using T = std::decay_t<decltype(access(std::declval<RefineOptions&>()))>;
  return {name, [access](const RefineOptions& o) { return py::cast(access(o)); },
          [access, name](RefineOptions& o, const py::handle& v) { access(o) = cast_option<T>(name, v); }};
}

template <class Enum, class Access>
Keyword enumeration_at(const char* name, const std::vector<OptionName<Enum>>& names, Access access) {
  return {name, [&names, access](const RefineOptions& o) { return py::cast(option_name(names, access(o))); },
          [&names, access, name](RefineOptions& o, const py::handle& v) {
            const auto text = cast_option<std::string>(name, v);
            const auto value = parse_option_name(names, text);
            if (!value)
              throw std::invalid_argument(std::string(name) + " must be " +
                                          join_alternatives(canonical_names(names), "'") + ", got '" + text + "'");
            access(o) = *value;
          }};
}

// RefineOptions::*member, or (RefineOptions::*part).*member.
template <class T>
auto member_of(T RefineOptions::*member) {
  return [member](auto& o) -> auto& { return o.*member; };
}
template <class Part, class T>
auto member_of(Part RefineOptions::*part, T Part::*member) {
  return [ part, member ](auto& o) -> auto& { return (o.*part).*member; };
}

template <class... Members>
Keyword field(const char* name, Members... members) {
  return field_at(name, member_of(members...));
}
template <class Enum, class... Members>
Keyword enumeration(const char* name, const std::vector<OptionName<Enum>>& names, Members... members) {
  return enumeration_at(name, names, member_of(members...));
}

const std::vector<Keyword>& refine_keywords() {
  using O = RefineOptions;
  static const std::vector<Keyword> keywords = {
      enumeration("criterion", criterion_names(), &O::criterion),
      enumeration("scheme", scheme_names(), &O::flow, &FlowOptions::scheme),
      enumeration("divergence", divergence_names(), &O::flow, &FlowOptions::divergence),
      field("band_rings", &O::flow, &FlowOptions::band_rings),
      field("reinit_interval", &O::flow, &FlowOptions::reinit_interval),
      field("max_steps", &O::flow, &FlowOptions::max_steps),
      // One scale for both indicators: only the criterion's own is used.
      {"gamma", [](const RefineOptions& o) { return py::cast(o.concavity.gamma); },
       [](RefineOptions& o, const py::handle& v) {
         o.concavity.gamma = o.colour.gamma = cast_option<double>("gamma", v);
       }},
      field("balloon", &O::flow, &FlowOptions::balloon),
      field("time_step", &O::flow, &FlowOptions::time_step),
      field("explicit_stability", &O::flow, &FlowOptions::explicit_stability),
      field("convergence_tolerance", &O::flow, &FlowOptions::convergence_tolerance),
      field("single_level_set", &O::single_level_set),
      field("keep_segments", &O::flow, &FlowOptions::keep_segments),
      field("evolve_interfaces_once", &O::flow, &FlowOptions::evolve_interfaces_once),
      field("measure_bare_product", &O::measure_bare_product),
      field("search_width", &O::search, &SearchOptions::width),
      // None = automatic_fidelity(criterion).
      {"fidelity", [](const RefineOptions& o) { return o.search.fidelity ? py::cast(*o.search.fidelity) : py::none(); },
       [](RefineOptions& o, const py::handle& v) {
         if (v.is_none())
           o.search.fidelity.reset();
         else
           o.search.fidelity = cast_option<double>("fidelity", v);
       }},
      enumeration("colour_measure", colour_measure_names(), &O::colour, &ColourOptions::measure),
  };
  return keywords;
}

// refine()'s inputs beside the options (per-vertex data and the callback); None by default.
constexpr const char* kRefineInputs[] = {"vertex_colours", "corner_colours", "indicator", "progress"};

py::dict refine_defaults() {
  const RefineOptions defaults;
  py::dict out;
  for (const auto& k : refine_keywords()) out[k.name] = k.get(defaults);
  return out;
}

std::string known_keywords() {
  std::vector<std::string> names;
  for (const auto& k : refine_keywords()) names.emplace_back(k.name);
  for (const char* name : kRefineInputs) names.emplace_back(name);
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

// Options from refine()'s keywords; inputs (kRefineInputs) are left in `inputs`. Unknown keywords and wrong types
// raise std::invalid_argument naming the keyword.
RefineOptions parse_keywords(const py::kwargs& kwargs, py::dict& inputs) {
  RefineOptions options;
  for (const auto& [key, value] : kwargs) {
    const std::string name = py::str(key);
    bool known = false;
    for (const auto& k : refine_keywords())
      if (name == k.name) {
        k.set(options, value);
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

// "criterion='concavity', scheme='explicit', ...": the defaults as the docstring lists them.
std::string defaults_text() {
  std::string out;
  for (const auto& [key, value] : refine_defaults())
    out += (out.empty() ? "" : ", ") + py::str(key).cast<std::string>() + "=" + py::repr(value).cast<std::string>();
  return out;
}

}  // namespace

void bind_refine(py::module_& m) {
  static py::exception<Cancelled> cancelled(m, "Cancelled");
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const Cancelled& e) {
      cancelled(e.what());
    }
  });
  m.def("refine_defaults", &refine_defaults,
        "The default of every refine() option, from a default-constructed RefineOptions: {keyword: value}. The "
        "command line and the Blender add-on take their defaults from the same place.");
  // The keyword list with its defaults is generated, so the docstring cannot disagree with refine_defaults().
  static const std::string refine_doc =
      "refine(V, F, face_labels, **options)\n\n" +
      std::string(R"doc(Refine a segmentation with the geodesic active contour flow (Kaplansky & Tal 2009, Algorithm 1).

V: float64 (n, 3); F: int32/int64 (m, 3); face_labels: integer (m,), -1 = unlabelled.
criterion: 'concavity' (g of Eq. 5), 'colour' (Section 7.1: vertex_colours (n, 3) or corner_colours (m, 3, 3),
sRGB in [0, 1]; colour_measure 'hue' (the paper's) or 'lab'), 'constriction' (g = 1) or 'custom' (indicator:
float (n,) in [0, 1]). keep_segments: no segment loses its last vertex (none vanishes).
search_width: the half-width of the tube around each boundary between labelled segments, as a fraction of
sqrt(area of the smaller segment); the boundary moves to the best place in its tube on either side, and stays
inside it. fidelity: the weight of the area between the result and the input, as a fraction of 1 / half-width;
None = the criterion's automatic value (weaker for 'constriction', where a loop must be free to travel to a neck),
reported in report['search']['fidelity'].
search_width=0, fidelity=0: the paper's pure flow of Eq. 4.
scheme: 'explicit' or 'semi_implicit'. divergence: 'weak' (P1 weak form: stable on any mesh) or
'paper' (Eq. 10's W_div of the quadratic-fit W_grad: unstable on irregular meshes, kept to compare). gamma: Eq. 5 scale, 0 = automatic. balloon: nu of Section 7.1,
> 0 grows labelled segments. max_steps: the step cap, -1 = automatic (report['max_steps']: a safety net, runs end stationary before it),
0 = no flow (the labels through level sets and back). time_step: 0 = automatic; explicit_stability: the automatic explicit step as a
fraction of its stability bound, in (0, 1]. single_level_set: the paper's one-U mode (two-colourable
segmentations only). evolve_interfaces_once: the explicit weak scheme steps a two-phase interface once, not once
per side (same result, False to compare). measure_bare_product: fill report['seconds']['bare_product'] with the
bare-product yardstick (costs time; for benchmarks). progress(fraction, curves) is called every reinitialisation period; returning False cancels
and raises Cancelled. The GIL is released while the flow runs.
Returns a dict: face_labels (m,), vertex_labels (n,), curves (list of dicts: points (k,3), faces (k,),
barycentric (k,3), edges (k,) (-1 inside a face: a junction), edge_t (k,), closed, segments (a, b), length,
centroid (the mean of its points: with criterion='constriction', where and how wide the constriction is)),
indicator (n,), report (dict).)doc") +
      "\n\nOptions and their defaults (refine_defaults()): " + defaults_text() +
      "; inputs (None by default): vertex_colours, corner_colours, indicator, "
      "progress. An unknown keyword or a value of the wrong type raises ValueError.";
  m.def(
      "refine",
      [](const py::array& V, const py::array& F, const py::array& face_labels, const py::kwargs& kwargs) {
        const Vertices v = to_vertices(V);
        const Faces f = to_faces(F);
        const IntVector labels = to_int_vector(face_labels, "face_labels", f.rows());
        py::dict inputs;
        RefineOptions options = parse_keywords(kwargs, inputs);
        const py::object vertex_colours = inputs["vertex_colours"], corner_colours = inputs["corner_colours"];
        const py::object indicator = inputs["indicator"], progress = inputs["progress"];
        if (!vertex_colours.is_none() && !corner_colours.is_none())
          throw std::invalid_argument("give vertex_colours or corner_colours, not both");
        if ((!vertex_colours.is_none() || !corner_colours.is_none()) && options.criterion != Criterion::Colour)
          throw std::invalid_argument("colours are only used with criterion='colour'");
        if (options.criterion == Criterion::Colour) {
          if (vertex_colours.is_none() && corner_colours.is_none())
            throw std::invalid_argument("criterion='colour' needs vertex_colours (n, 3) or corner_colours (m, 3, 3)");
          if (!vertex_colours.is_none()) {
            options.vertex_colours = to_colours(vertex_colours, "vertex_colours", v.rows());
            check_colours(options.vertex_colours, v.rows(), "vertex_colours");
          } else {
            const Colours corners = to_colours(corner_colours, "corner_colours", 3 * f.rows());
            check_colours(corners, 3 * f.rows(), "corner_colours");
            options.vertex_colours = corner_to_vertex_colours(f, v, corners, static_cast<int>(v.rows()));
          }
        }
        if (!indicator.is_none()) {
          if (options.criterion != Criterion::Custom)
            throw std::invalid_argument("indicator is only used with criterion='custom'");
          auto g = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(indicator);
          if (!g || g.ndim() != 1 || g.shape(0) != v.rows())
            throw std::invalid_argument("indicator must be a float array of shape (" + std::to_string(v.rows()) + ",)");
          options.indicator = Eigen::Map<const Vector>(g.data(), g.shape(0));
        } else if (options.criterion == Criterion::Custom) {
          throw std::invalid_argument("criterion='custom' needs indicator, one value in [0, 1] per vertex");
        }
        if (!progress.is_none()) {
          options.progress = [progress](double fraction, const ZeroLevelSet& curves) {
            py::gil_scoped_acquire acquire;
            const py::object answer = progress(fraction, curves_to_list(curves));
            return answer.is_none() || answer.cast<bool>();
          };
        }
        RefineResult result;
        {
          py::gil_scoped_release release;
          result = refine(v, f, labels, options);
        }
        py::dict out;
        out["face_labels"] = to_numpy(result.face_labels);
        out["vertex_labels"] = to_numpy(result.vertex_labels);
        out["curves"] = curves_to_list(result.curves);
        out["indicator"] = py::array_t<double>(result.indicator.size(), result.indicator.data());
        out["report"] = report_to_dict(result.report);
        return out;
      },
      py::arg("V"), py::arg("F"), py::arg("face_labels"), refine_doc.c_str());
}

}  // namespace segrefine::python
