#include <pybind11/functional.h>
#include <pybind11/stl.h>

#include <functional>
#include <string>
#include <vector>

#include "bind_options.h"
#include "convert.h"
#include "segrefine/colour.h"
#include "segrefine/refine.h"
#include "segrefine/report_json.h"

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

// The report the command line writes, parsed: the file and the dict cannot disagree.
py::dict report_to_dict(const RefineResult& result) {
  return py::module_::import("json").attr("loads")(report_json(result));
}

// refine() and detail.refine(): the options from the keywords, the inputs checked, the result as a dict.
py::dict refine_call(const py::array& V, const py::array& F, const py::array& face_labels, const py::kwargs& kwargs,
                     const detail::RefineSwitches& switches) {
  const Vertices v = to_vertices(V);
  const Faces f = to_faces(F);
  const IntVector labels = to_int_vector(face_labels, "face_labels", f.rows());
  py::dict inputs;
  RefineOptions options = parse_refine_keywords(kwargs, inputs);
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
    result = detail::refine(v, f, labels, options, switches);
  }
  py::dict out;
  out["face_labels"] = to_numpy(result.face_labels);
  out["vertex_labels"] = to_numpy(result.vertex_labels);
  out["curves"] = curves_to_list(result.curves);
  out["indicator"] = py::array_t<double>(result.indicator.size(), result.indicator.data());
  out["report"] = report_to_dict(result);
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
reported in report['search']['fidelity']. vanishing_depth: a segment no deeper than this fraction of sqrt(mesh
area) (or 3 mean edge lengths, the larger) may vanish; deeper ones keep a core.
search_width=0, fidelity=0: the paper's pure flow of Eq. 4.
scheme: 'explicit' or 'semi_implicit'. divergence: 'weak' (P1 weak form: stable on any mesh) or
'paper' (Eq. 10's W_div of the quadratic-fit W_grad: unstable on irregular meshes; reproduces the paper). gamma: Eq. 5 scale, 0 = automatic. balloon: nu, the speed times g at which
labelled segments grow into the unlabelled region (< 0: shrink). max_steps: the step cap, -1 = automatic (report['max_steps']: a safety net, runs end stationary before it),
0 = no flow (the labels through level sets and back). time_step: 0 = automatic; explicit_stability: the automatic explicit step as a
fraction of its stability bound, in (0, 1]. single_level_set: the paper's one-U mode (two-colourable
segmentations only). progress(fraction, curves) is called every reinitialisation period; returning False cancels
and raises Cancelled. The GIL is released while the flow runs.
Returns a dict: face_labels (m,), vertex_labels (n,), curves (list of dicts: points (k,3), faces (k,),
barycentric (k,3), edges (k,) (-1 inside a face: a junction), edge_t (k,), closed, segments (a, b), length,
centroid (the mean of its points: with criterion='constriction', where and how wide the constriction is)),
indicator (n,), report (dict).)doc") +
      "\n\nOptions and their defaults (refine_defaults(); limits: options_schema()): " + refine_defaults_text() +
      "; inputs (None by default): vertex_colours, corner_colours, indicator, "
      "progress. An unknown keyword or a value of the wrong type raises ValueError.";
  m.def(
      "refine",
      [](const py::array& V, const py::array& F, const py::array& face_labels, const py::kwargs& kwargs) {
        return refine_call(V, F, face_labels, kwargs, {});
      },
      py::arg("V"), py::arg("F"), py::arg("face_labels"), refine_doc.c_str());
  py::module_ hooks = m.def_submodule(
      "detail", "Switches for tests and benchmarks: they change how refine() does its work, not its result.");
  hooks.def(
      "refine",
      [](const py::array& V, const py::array& F, const py::array& face_labels, const py::kwargs& kwargs) {
        detail::RefineSwitches switches;
        py::kwargs options;
        for (const auto& [key, value] : kwargs) {
          const std::string name = py::str(key);
          if (name == "evolve_interfaces_once")
            switches.flow.evolve_interfaces_once = value.cast<bool>();
          else if (name == "measure_bare_product")
            switches.measure_bare_product = value.cast<bool>();
          else
            options[key] = value;
        }
        return refine_call(V, F, face_labels, options, switches);
      },
      py::arg("V"), py::arg("F"), py::arg("face_labels"),
      "detail.refine(V, F, face_labels, **options): refine() with two more keywords, evolve_interfaces_once=True "
      "(False: the explicit weak scheme steps a two-phase interface once per side) and measure_bare_product=False "
      "(True: fill report['seconds']['bare_product'], the benchmarks' yardstick; costs time).");
}

}  // namespace segrefine::python
