#include <pybind11/functional.h>
#include <pybind11/stl.h>

#include "convert.h"
#include "segrefine/colour.h"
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
                          py::arg("steps") = r.seconds_steps,
                          py::arg("reinitialise") = r.seconds_reinitialise, py::arg("periods") = r.seconds_periods,
                          py::arg("bare_product") = r.seconds_bare_product,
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
                         py::arg("sweeps") = r.search_sweeps,
                         py::arg("fidelity") = r.fidelity);
  d["energy_before"] = r.energy_before;
  d["energy_after"] = r.energy_after;
  d["energy_history"] = r.energy_history;
  d["fit_kinds"] = py::dict(py::arg("quadratic") = r.fit_kind_counts[0],
                            py::arg("quadratic_two_ring") = r.fit_kind_counts[1],
                            py::arg("linear") = r.fit_kind_counts[2], py::arg("linear_two_ring") = r.fit_kind_counts[3]);
  py::list events;
  for (const auto& e : r.events)
    events.append(py::dict(py::arg("kind") = e.kind, py::arg("label") = e.label, py::arg("step") = e.step,
                           py::arg("components_before") = e.components_before,
                           py::arg("components_after") = e.components_after));
  d["events"] = events;
  return d;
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
  m.def(
      "refine",
      [](const py::array& V, const py::array& F, const py::array& face_labels, const std::string& criterion,
         const std::string& scheme, const std::string& divergence, int band_rings, int reinit_interval, int max_steps, double gamma, double balloon,
         double time_step, double explicit_stability, double convergence_tolerance, bool single_level_set,
         bool keep_segments, bool evolve_interfaces_once, bool measure_bare_product, double search_width,
         std::optional<double> fidelity, const py::object& vertex_colours, const py::object& corner_colours, const std::string& colour_measure,
         const py::object& indicator, const py::object& progress) {
        const Vertices v = to_vertices(V);
        const Faces f = to_faces(F);
        const IntVector labels = to_int_vector(face_labels, "face_labels", f.rows());
        RefineOptions options;
        if (criterion == "concavity") options.criterion = Criterion::Concavity;
        else if (criterion == "constriction") options.criterion = Criterion::Constriction;
        else if (criterion == "colour" || criterion == "color") options.criterion = Criterion::Colour;
        else if (criterion == "custom") options.criterion = Criterion::Custom;
        else throw std::invalid_argument("criterion must be 'concavity', 'colour', 'constriction' or 'custom', got '" + criterion + "'");
        if (!vertex_colours.is_none() && !corner_colours.is_none())
          throw std::invalid_argument("give vertex_colours or corner_colours, not both");
        if ((!vertex_colours.is_none() || !corner_colours.is_none()) && options.criterion != Criterion::Colour)
          throw std::invalid_argument("colours are only used with criterion='colour'");
        if (options.criterion == Criterion::Colour) {
          if (vertex_colours.is_none() && corner_colours.is_none())
            throw std::invalid_argument("criterion='colour' needs vertex_colours (n, 3) or corner_colours (m, 3, 3)");
          if (colour_measure == "hue") options.colour.measure = ColourMeasure::Hue;
          else if (colour_measure == "lab") options.colour.measure = ColourMeasure::Lab;
          else throw std::invalid_argument("colour_measure must be 'hue' or 'lab', got '" + colour_measure + "'");
          options.colour.gamma = gamma;
          if (!vertex_colours.is_none()) {
            options.vertex_colours = to_colours(vertex_colours, "vertex_colours", v.rows());
            check_colours(options.vertex_colours, v.rows(), "vertex_colours");
          } else {
            const Colours corners = to_colours(corner_colours, "corner_colours", 3 * f.rows());
            check_colours(corners, 3 * f.rows(), "corner_colours");
            options.vertex_colours = corner_to_vertex_colours(f, v, corners, static_cast<int>(v.rows()));
          }
        }
        if (scheme == "semi_implicit") options.flow.scheme = Scheme::SemiImplicit;
        else if (scheme == "explicit") options.flow.scheme = Scheme::Explicit;
        else throw std::invalid_argument("scheme must be 'semi_implicit' or 'explicit', got '" + scheme + "'");
        if (divergence == "weak") options.flow.divergence = Divergence::Weak;
        else if (divergence == "paper") options.flow.divergence = Divergence::Paper;
        else throw std::invalid_argument("divergence must be 'weak' or 'paper', got '" + divergence + "'");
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
        options.concavity.gamma = gamma;
        options.flow.band_rings = band_rings;
        options.flow.reinit_interval = reinit_interval;
        options.flow.max_steps = max_steps;
        options.flow.balloon = balloon;
        options.flow.time_step = time_step;
        options.flow.explicit_stability = explicit_stability;
        options.flow.convergence_tolerance = convergence_tolerance;
        options.single_level_set = single_level_set;
        options.flow.keep_segments = keep_segments;
        options.flow.evolve_interfaces_once = evolve_interfaces_once;
        options.measure_bare_product = measure_bare_product;
        options.search.width = search_width;
        options.search.fidelity = fidelity;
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
      py::arg("V"), py::arg("F"), py::arg("face_labels"), py::kw_only(), py::arg("criterion") = "concavity",
      py::arg("scheme") = "explicit", py::arg("divergence") = "weak", py::arg("band_rings") = 5, py::arg("reinit_interval") = 40,
      py::arg("max_steps") = -1, py::arg("gamma") = 0.0, py::arg("balloon") = 0.0, py::arg("time_step") = 0.0,
      py::arg("explicit_stability") = FlowOptions().explicit_stability, py::arg("convergence_tolerance") = 0.02, py::arg("single_level_set") = false, py::arg("keep_segments") = false,
      py::arg("evolve_interfaces_once") = true, py::arg("measure_bare_product") = false,
      py::arg("search_width") = SearchOptions().width, py::arg("fidelity") = py::none(),
      py::arg("vertex_colours") = py::none(), py::arg("corner_colours") = py::none(), py::arg("colour_measure") = "hue",
      py::arg("indicator") = py::none(),
      py::arg("progress") = py::none(),
      R"doc(Refine a segmentation with the geodesic active contour flow (Kaplansky & Tal 2009, Algorithm 1).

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
scheme: 'explicit' (default) or 'semi_implicit'. divergence: 'weak' (default, P1 weak form: stable on any mesh) or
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
indicator (n,), report (dict).)doc");
}

}  // namespace segrefine::python
