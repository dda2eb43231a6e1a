// refine() as a pipeline of named stages: set-up (validation, operators, indicator), the boundary search, the label
// <-> phase map (phase_map.h), the flow loop with its convergence monitor, and the outputs with their topology
// events.
#include "segrefine/refine.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <limits>
#include <map>
#include <optional>
#include <sstream>

#include "phase_map.h"
#include "segrefine/convergence.h"
#include "segrefine/cpu_clock.h"
#include "segrefine/labels.h"
#include "segrefine/options_schema.h"
#include "segrefine/working_mesh.h"

namespace segrefine {
namespace {

double seconds_since(double start) { return thread_seconds() - start; }

// The progress fraction a run reports until it ends: 1 means stationary.
constexpr double kProgressBeforeTheEnd = 0.99;

void check_labels(const IntVector& face_labels, int num_faces) {
  if (face_labels.size() != num_faces) {
    std::ostringstream s;
    s << "face_labels has " << face_labels.size() << " entries for " << num_faces << " faces";
    throw std::invalid_argument(s.str());
  }
  for (Eigen::Index f = 0; f < face_labels.size(); ++f)
    if (face_labels(f) < -1) {
      std::ostringstream s;
      s << "face_labels[" << f << "] = " << face_labels(f) << " is not a label (-1 or a non-negative integer)";
      throw std::invalid_argument(s.str());
    }
}

Vector indicator_for(const Vertices& V, const Faces& F, const DifferentialOperators& ops, const RefineOptions& options,
                     double& gamma) {
  switch (options.criterion) {
    case Criterion::Concavity:
      return concavity_indicator(V, F, ops, options.concavity, &gamma);
    case Criterion::Constriction:
      return Vector::Ones(V.rows());
    case Criterion::Colour:
      return colour_indicator(V, ops, options.vertex_colours, options.colour, &gamma);
    case Criterion::Custom:
      if (options.indicator.size() != V.rows())
        throw std::invalid_argument("the custom indicator needs one value per vertex");
      for (Eigen::Index v = 0; v < V.rows(); ++v)
        if (!(options.indicator(v) >= 0 && options.indicator(v) <= 1))
          throw std::invalid_argument("indicator[" + std::to_string(v) + "] is not in [0, 1]");
      return options.indicator;
  }
  throw std::invalid_argument("unknown criterion");
}

// Set-up: the operators the flow and the criterion need, and g. The weak-form flow needs only the fits' curvature
// (and the colour criterion the gradient); only the paper's divergence mode evaluates W_grad and W_div in the bands.
DifferentialOperators set_up(const Vertices& V, const Faces& F, const IntVector& face_labels,
                             const RefineOptions& options, RefineResult& result) {
  const bool paper = options.flow.divergence == Divergence::Paper;
  DifferentialOperators ops =
      build_operators(V, F, {}, OperatorOptions{paper || options.criterion == Criterion::Colour, paper});
  check_labels(face_labels, ops.topology.num_faces);
  RefineReport& report = result.report;
  result.indicator = indicator_for(V, F, ops, options, report.gamma);
  report.fit_kind_counts.assign(4, 0);
  for (const auto& fit : ops.fits) ++report.fit_kind_counts[static_cast<int>(fit.kind)];
  return ops;
}

// The global step of the refinement energy: boundaries move to the best place in their tubes, on either side.
SearchResult search_stage(const Vertices& V, const Faces& F, const MeshTopology& t, const IntVector& face_labels,
                          const Vector& g, const RefineOptions& options, RefineReport& report) {
  const auto start = thread_seconds();
  SearchOptions search_options = options.search;
  if (!search_options.fidelity) search_options.fidelity = automatic_fidelity(options.criterion);
  report.fidelity = *search_options.fidelity;
  SearchResult search =
      search_boundaries(V, F, t, face_labels, g, search_options, flow_confined_to_tubes(options.criterion));
  if (options.flow.keep_segments) {
    // A segment the search emptied gets its faces back (the flow then keeps it).
    std::map<int, int> count;
    for (int f = 0; f < t.num_faces; ++f) ++count[search.face_labels(f)];
    for (int f = 0; f < t.num_faces; ++f)
      if (!count.count(face_labels(f))) search.face_labels(f) = face_labels(f);
  }
  report.search_tubes = search.tubes;
  report.search_sweeps = search.sweeps;
  report.vanishing_depth = search.vanishing_depth;
  for (int f = 0; f < t.num_faces; ++f) report.search_faces_changed += search.face_labels(f) != face_labels(f);
  report.seconds_search = seconds_since(start);
  return search;
}

// The curves of the flow's current phases. Every vertex next to another phase lies in a band: on large meshes the
// extraction looks only there, so it costs O(band), not O(mesh). A plain edge scan is faster while the bands cover
// much of the mesh.
ZeroLevelSet current_curves(const Vertices& V, const Faces& F, const MeshTopology& t, const LevelSetFlow& flow) {
  const bool small_band = 4 * static_cast<int64_t>(flow.band_size()) < t.num_vertices;
  return extract_zero_level_set(
      V, F, t, flow.vertex_phases(), [&](int v, int phase) { return flow.phi(v, phase); },
      small_band ? &flow.band_vertices() : nullptr);
}

// Algorithm 1, Steps 2-5, from the flow's initial curves: steps in periods of reinit_interval (or until a band is
// exhausted); at the end of each, the convergence test (convergence.h), the progress callback, then Step 1 again.
// Returns the step at which each phase was first seen empty (-1: never).
std::vector<int> flow_loop(const Vertices& V, const Faces& F, const MeshTopology& t, const Vector& g,
                           const ZeroLevelSet& initial_curves, LevelSetFlow& flow, const RefineOptions& options,
                           bool measure_bare_product, RefineReport& report) {
  const auto flow_start = thread_seconds();
  const int max_steps = report.max_steps;
  ConvergenceMonitor convergence(V, t, options.flow, initial_curves, curve_energy(initial_curves, F, g),
                                 flow.mean_edge_length());
  int period_steps = 0;
  double bare_seconds = 0, bare_overhead = 0;
  std::vector<int> vanished_at(flow.num_phases(), -1);
  report.reason = "step cap";
  // No two phases meet (a single segment): nothing can move, the input is the stationary state.
  if (initial_curves.curves.empty()) {
    report.converged = true;
    report.reason = "no boundaries";
  }
  for (int step = 1; step <= max_steps && !report.converged; ++step) {
    const auto step_start = thread_seconds();
    flow.step();
    report.seconds_steps += seconds_since(step_start);
    report.steps = step;
    ++period_steps;
    if (period_steps < options.flow.reinit_interval && !flow.band_exhausted() && step < max_steps) continue;
    // The yardstick of a step's cost: one bare operator pass over this period's bands (excluded from the timings).
    if (measure_bare_product) {
      const auto bare_start = thread_seconds();
      bare_seconds += flow.bare_product_seconds(2) * period_steps;
      bare_overhead += seconds_since(bare_start);
    }
    const auto period_start = thread_seconds();
    if (!flow.bounded()) flow.throw_diverged();
    flow.dissolve_faceless_phases();
    const ZeroLevelSet current = current_curves(V, F, t, flow);
    const double energy = curve_energy(current, F, g);
    const bool stationary = convergence.end_period(current, energy, period_steps * flow.time_step(), flow);
    report.energy_history.push_back(energy);
    for (int p = 0; p < flow.num_phases(); ++p)
      if (flow.phase_size(p) == 0 && vanished_at[p] < 0) vanished_at[p] = step;
    // The fraction done: whichever is further, the convergence or the steps toward the cap; 1 only once stationary.
    const double fraction =
        stationary ? 1.0
                   : std::min(kProgressBeforeTheEnd,
                              std::max(convergence.progress(), static_cast<double>(step) / std::max(1, max_steps)));
    if (options.progress && !options.progress(fraction, current)) throw Cancelled();
    period_steps = 0;
    if (stationary) {
      report.converged = true;
      report.reason = "stationary";
      break;
    }
    if (step < max_steps) {
      report.seconds_periods += seconds_since(period_start);
      const auto reinit_start = thread_seconds();
      flow.reinitialise();
      report.seconds_reinitialise += seconds_since(reinit_start);
      ++report.reinitialisations;
      report.max_band_size = std::max(report.max_band_size, flow.band_size());
    }
  }
  // A phase that wins no face at the end is gone from the face labels whatever its size (a core of long, thin
  // faces): it gives up its vertices as well, so the face and vertex labels, the curves and the events agree.
  flow.dissolve_faceless_phases(std::numeric_limits<int>::max());
  for (int p = 0; p < flow.num_phases(); ++p)
    if (flow.phase_size(p) == 0 && vanished_at[p] < 0) vanished_at[p] = report.steps;
  report.seconds_flow = seconds_since(flow_start) - bare_overhead;
  report.band_rebuilds = flow.band_rebuilds();
  report.mass_scaled_vertices = flow.mass_scaled_vertices();
  report.solver_iterations = flow.solver_iterations();
  report.solver_retries = flow.solver_retries();
  if (measure_bare_product)
    report.seconds_bare_product = report.steps > 0 ? bare_seconds / report.steps : flow.bare_product_seconds(2);
  return vanished_at;
}

// Segments that vanished, split or merged between the input's vertex labels and the result's, in the order of
// map.labels; then the segments too small to own a vertex (numerical note 8b), gone before the flow starts.
// vanished_at (per phase = per label; empty in single level set mode, whose phases are colours): the step at which
// a segment was first seen empty, else the last step.
std::vector<TopologyEvent> topology_events(const MeshTopology& t, const PhaseMap& map, const IntVector& labels_before,
                                           const IntVector& labels_after, const std::vector<int>& vanished_at,
                                           int last_step) {
  std::map<int, int> index;
  for (size_t i = 0; i < map.labels.size(); ++i) index[map.labels[i]] = static_cast<int>(i);
  auto components = [&](const IntVector& labels) {
    IntVector dense(labels.size());
    for (Eigen::Index v = 0; v < labels.size(); ++v) dense(v) = index.at(labels(v));
    std::vector<int> count;
    label_components(t, dense, count);
    count.resize(map.labels.size(), 0);
    return count;
  };
  const std::vector<int> before = components(labels_before), after = components(labels_after);
  std::vector<TopologyEvent> events;
  for (size_t i = 0; i < map.labels.size(); ++i) {
    TopologyEvent event{"", map.labels[i], last_step, before[i], after[i]};
    if (before[i] > 0 && after[i] == 0) {
      event.kind = "vanished";
      if (i < vanished_at.size() && vanished_at[i] >= 0) event.step = vanished_at[i];
    } else if (after[i] > before[i]) {
      event.kind = "split";
    } else if (after[i] < before[i]) {
      event.kind = "merged";
    }
    if (!event.kind.empty()) events.push_back(event);
  }
  for (size_t i = 0; i < map.labels.size(); ++i)
    if (before[i] == 0) events.push_back({"vanished", map.labels[i], 0, 0, 0});
  return events;
}

}  // namespace

double curve_energy(const ZeroLevelSet& curves, const Faces& F, const Vector& g) {
  auto g_at = [&](const CurvePoint& p) {
    return p.barycentric(0) * g(F(p.face, 0)) + p.barycentric(1) * g(F(p.face, 1)) + p.barycentric(2) * g(F(p.face, 2));
  };
  double J = 0;
  for (const auto& c : curves.curves) {
    const size_t n = c.points.size();
    for (size_t i = 0; i + 1 < n + (c.closed ? 1 : 0); ++i) {
      const CurvePoint& p = c.points[i];
      const CurvePoint& q = c.points[(i + 1) % n];
      J += (p.xyz - q.xyz).norm() * 0.5 * (g_at(p) + g_at(q));
    }
  }
  return J;
}

double automatic_fidelity(Criterion criterion) { return criterion == Criterion::Constriction ? 0.02 : 0.6; }

bool flow_confined_to_tubes(Criterion criterion) { return criterion != Criterion::Constriction; }

RefineResult refine(const Vertices& V, const Faces& F, const IntVector& face_labels, const RefineOptions& options) {
  return detail::refine(V, F, face_labels, options, {});
}

namespace {

// The refinement on the mesh as it is.
RefineResult refine_mesh(const Vertices& V, const Faces& F, const IntVector& face_labels, const RefineOptions& options,
                         const detail::RefineSwitches& switches) {
  const auto start = thread_seconds();
  RefineResult result;
  RefineReport& report = result.report;
  const DifferentialOperators ops = set_up(V, F, face_labels, options, result);
  report.working_faces = static_cast<int>(F.rows());
  const MeshTopology& t = ops.topology;
  const Vector& g = result.indicator;
  SearchResult search = search_stage(V, F, t, face_labels, g, options, report);

  // Phases, and the input's and the search's labels in them.
  const PhaseMap map = map_phases(t, face_labels, options.single_level_set);
  const IntVector initial_vertex_labels = vertex_labels_from_faces(V, F, t, face_labels);
  const IntVector input_phases = vertex_labels_from_faces(V, F, t, map.phases_of(face_labels));
  const IntVector initial_phases = vertex_labels_from_faces(V, F, t, map.phases_of(search.face_labels));
  FlowConstraints constraints;
  if (!search.free_vertices.empty()) {
    constraints.free_vertices = std::move(search.free_vertices);
    constraints.fidelity = std::move(search.fidelity_rate);
    constraints.reference_phases = input_phases;
    constraints.unconfined_phase = map.unlabelled_phase();
  }
  LevelSetFlow flow(V, F, ops, g, initial_phases, map.num_phases(), options.flow, map.balloon_phases(),
                    std::move(constraints), switches.flow);
  const ZeroLevelSet initial_curves = current_curves(V, F, t, flow);
  // The input's boundaries: through the midpoints of the edges whose ends differ, as the flow would start from them.
  report.energy_before =
      curve_energy(extract_zero_level_set(V, F, t, input_phases,
                                          [&](int v, int phase) { return input_phases(v) == phase ? -1.0 : 1.0; }),
                   F, g);
  report.time_step = flow.time_step();
  report.max_steps = options.flow.max_steps >= 0 ? options.flow.max_steps
                                                 : flow.automatic_max_steps(!flow_confined_to_tubes(options.criterion));
  report.mean_edge_length = flow.mean_edge_length();
  report.max_band_size = flow.band_size();
  report.seconds_precompute = seconds_since(start);

  const std::vector<int> vanished_at =
      flow_loop(V, F, t, g, initial_curves, flow, options, switches.measure_bare_product, report);

  // Outputs: curves, vertex and face labels in the caller's labels, topology events.
  const auto output_start = thread_seconds();
  ZeroLevelSet curves = current_curves(V, F, t, flow);
  labels_from_phases(map, F, t, flow, initial_vertex_labels, options.flow.keep_segments, curves, result);
  report.events = topology_events(t, map, initial_vertex_labels, result.vertex_labels,
                                  map.single_level_set ? std::vector<int>() : vanished_at, report.steps);
  report.energy_after = curve_energy(curves, F, g);
  report.curve_count = static_cast<int>(curves.curves.size());
  for (const auto& c : curves.curves) report.curve_length += curve_length(c);
  report.band_size = flow.band_size();
  result.curves = std::move(curves);
  report.seconds_output = seconds_since(output_start);
  return result;
}

// The longest edge of the mesh to refine on when the input is too coarse for its segments (boundary_search.h), else
// 0: a third of the scale-free vanishing depth, so that depth decides which segments may vanish. `topology` gets the
// input's when the question needed it.
double working_edge(const Vertices& V, const Faces& F, const IntVector& face_labels, const RefineOptions& options,
                    std::optional<MeshTopology>& topology) {
  if (options.search.width == 0 || options.search.vanishing_depth == 0 || options.flow.divergence == Divergence::Paper)
    return 0;  // the paper's flow and operators, and 3 edges alone by choice, refine the mesh as it is
  if (F.size() == 0 || F.minCoeff() < 0 || F.maxCoeff() >= V.rows()) return 0;  // refine_mesh's error
  const auto per_vertex = [&](Eigen::Index rows) { return rows == 0 || rows == V.rows(); };
  if (!per_vertex(options.vertex_colours.rows()) || !per_vertex(options.indicator.size())) return 0;
  double area = 0, edges = 0;
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const Vec3 p0 = V.row(F(f, 0)), p1 = V.row(F(f, 1)), p2 = V.row(F(f, 2));
    area += 0.5 * (p1 - p0).cross(p2 - p0).norm();
    edges += (p1 - p0).norm() + (p2 - p1).norm() + (p0 - p2).norm();
  }
  const double depth = options.search.vanishing_depth * std::sqrt(area);
  if (!(kVanishingDepthRings * edges / (3.0 * F.rows()) > depth)) return 0;  // fine enough (or not finite)
  check_labels(face_labels, static_cast<int>(F.rows()));
  topology = build_topology(V, F);
  return too_coarse_for_segments(V, F, *topology, face_labels, options.search) ? depth / kVanishingDepthRings : 0;
}

}  // namespace

RefineResult detail::refine(const Vertices& V, const Faces& F, const IntVector& face_labels,
                            const RefineOptions& options, const RefineSwitches& switches) {
  validate(options);
  std::optional<MeshTopology> topology;
  const double max_edge = working_edge(V, F, face_labels, options, topology);
  const std::optional<WorkingMesh> split =
      max_edge > 0 ? split_long_edges(V, F, max_edge) : std::optional<WorkingMesh>();
  if (!split) return refine_mesh(V, F, face_labels, options, switches);
  // The outputs are the input mesh's: labels of its faces and vertices, curves through its faces.
  const WorkingMesh& w = *split;
  const MeshTopology& input = *topology;
  RefineOptions o = options;
  if (o.vertex_colours.rows() > 0) o.vertex_colours = working_vertex_values(w, F, options.vertex_colours);
  if (o.indicator.size() > 0) o.indicator = working_vertex_values(w, F, options.indicator).col(0);
  if (options.progress)
    o.progress = [&](double fraction, const ZeroLevelSet& curves) {
      return options.progress(fraction, input_curves(w, input, F, curves));
    };
  RefineResult result = refine_mesh(w.V, w.F, working_face_labels(w, face_labels), o, switches);
  result.face_labels = input_face_labels(w, input.num_faces, result.face_labels);
  result.vertex_labels = result.vertex_labels.head(V.rows()).eval();
  result.indicator = result.indicator.head(V.rows()).eval();
  result.curves = input_curves(w, input, F, result.curves);
  result.report.working_faces = static_cast<int>(w.F.rows());
  return result;
}

}  // namespace segrefine
