#include "segrefine/refine.h"

#include <algorithm>
#include <map>
#include <sstream>

#include "segrefine/convergence.h"
#include "segrefine/cpu_clock.h"
#include "segrefine/labels.h"

namespace segrefine {
namespace {

double seconds_since(double start) { return thread_seconds() - start; }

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

// Two colours for the segment adjacency graph (the paper's single U), or a clear error naming an odd cycle's edge.
std::map<int, int> two_colouring(const MeshTopology& t, const IntVector& face_labels) {
  std::map<int, std::vector<int>> adjacent;
  for (Eigen::Index e = 0; e < t.edges.rows(); ++e) {
    const int f = t.edge_faces(e, 0), g = t.edge_faces(e, 1);
    if (g < 0 || face_labels(f) == face_labels(g)) continue;
    adjacent[face_labels(f)].push_back(face_labels(g));
    adjacent[face_labels(g)].push_back(face_labels(f));
  }
  std::map<int, int> colour;
  for (Eigen::Index f = 0; f < face_labels.size(); ++f) {
    if (colour.count(face_labels(f))) continue;
    std::vector<int> queue = {face_labels(f)};
    colour[face_labels(f)] = 0;
    for (size_t head = 0; head < queue.size(); ++head) {
      const int a = queue[head];
      for (int b : adjacent[a]) {
        auto it = colour.find(b);
        if (it == colour.end()) {
          colour[b] = 1 - colour[a];
          queue.push_back(b);
        } else if (it->second == colour[a]) {
          std::ostringstream s;
          s << "single_level_set needs a two-colourable segmentation, but segments " << a << " and " << b
            << " are adjacent and close an odd cycle; use the default multi-phase mode";
          throw std::invalid_argument(s.str());
        }
      }
    }
  }
  return colour;
}

}  // namespace

double curve_energy(const ZeroLevelSet& curves, const Faces& F, const Vector& g) {
  auto g_at = [&](const CurvePoint& p) {
    return p.barycentric(0) * g(F(p.face, 0)) + p.barycentric(1) * g(F(p.face, 1)) +
           p.barycentric(2) * g(F(p.face, 2));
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

double automatic_fidelity(Criterion criterion) {
  return criterion == Criterion::Constriction ? 0.02 : 0.4;
}

RefineResult refine(const Vertices& V, const Faces& F, const IntVector& face_labels, const RefineOptions& options) {
  const auto start = thread_seconds();
  RefineResult result;
  RefineReport& report = result.report;
  // The weak-form flow needs only the fits' curvature (and the colour criterion the gradient); only the paper's
  // divergence mode evaluates W_grad and W_div in the bands.
  const bool paper = options.flow.divergence == Divergence::Paper;
  const DifferentialOperators ops =
      build_operators(V, F, {}, OperatorOptions{paper || options.criterion == Criterion::Colour, paper});
  const MeshTopology& t = ops.topology;
  check_labels(face_labels, t.num_faces);
  if (options.flow.max_steps < -1) throw std::invalid_argument("max_steps must be -1 (automatic) or non-negative");
  const int max_steps = options.flow.max_steps >= 0 ? options.flow.max_steps
                        : options.flow.scheme == Scheme::Explicit ? kAutomaticExplicitSteps
                                                                  : kAutomaticSemiImplicitSteps;
  report.max_steps = max_steps;
  result.indicator = indicator_for(V, F, ops, options, report.gamma);
  const Vector& g = result.indicator;
  report.fit_kind_counts.assign(4, 0);
  for (const auto& fit : ops.fits) ++report.fit_kind_counts[static_cast<int>(fit.kind)];

  // The global step of the refinement energy: boundaries move to the best place in their tubes, on either side.
  const auto search_start = thread_seconds();
  SearchOptions search_options = options.search;
  if (!search_options.fidelity) search_options.fidelity = automatic_fidelity(options.criterion);
  report.fidelity = *search_options.fidelity;
  SearchResult search = search_boundaries(V, F, t, face_labels, g, search_options);
  if (options.flow.keep_segments) {
    // A segment the search emptied gets its faces back (the flow then keeps it).
    std::map<int, int> count;
    for (int f = 0; f < t.num_faces; ++f) ++count[search.face_labels(f)];
    for (int f = 0; f < t.num_faces; ++f)
      if (!count.count(face_labels(f))) search.face_labels(f) = face_labels(f);
  }
  const IntVector& start_labels = search.face_labels;
  report.search_tubes = search.tubes;
  report.search_sweeps = search.sweeps;
  for (int f = 0; f < t.num_faces; ++f) report.search_faces_changed += start_labels(f) != face_labels(f);
  report.seconds_search = seconds_since(search_start);

  // Phases: one per label (the unlabelled -1 included), or the two colours of the single level set.
  std::vector<int> label_of_phase;
  std::map<int, int> phase_of_label;
  if (options.single_level_set) {
    phase_of_label = two_colouring(t, face_labels);
    label_of_phase = {0, 1};
  } else {
    for (Eigen::Index f = 0; f < face_labels.size(); ++f) phase_of_label.emplace(face_labels(f), 0);
    for (auto& [label, phase] : phase_of_label) {
      phase = static_cast<int>(label_of_phase.size());
      label_of_phase.push_back(label);
    }
  }
  const int num_phases = static_cast<int>(label_of_phase.size());
  IntVector face_phases(t.num_faces), input_face_phases(t.num_faces);
  for (int f = 0; f < t.num_faces; ++f) {
    face_phases(f) = phase_of_label.at(start_labels(f));
    input_face_phases(f) = phase_of_label.at(face_labels(f));
  }
  const IntVector initial_vertex_labels = vertex_labels_from_faces(V, F, t, face_labels);
  const IntVector input_phases = vertex_labels_from_faces(V, F, t, input_face_phases);
  const IntVector initial_phases = vertex_labels_from_faces(V, F, t, face_phases);
  // The balloon grows segments into unlabelled space; in single level set mode it grows colour 0.
  std::vector<char> balloon_phase(num_phases, 1);
  if (options.single_level_set)
    balloon_phase[1] = 0;
  else if (phase_of_label.count(-1))
    balloon_phase[phase_of_label.at(-1)] = 0;

  FlowConstraints constraints;
  if (!search.free_vertices.empty()) {
    constraints.free_vertices = std::move(search.free_vertices);
    constraints.fidelity = std::move(search.fidelity_rate);
    constraints.reference_phases = input_phases;
    if (phase_of_label.count(-1) && !options.single_level_set) constraints.unconfined_phase = phase_of_label.at(-1);
  }
  LevelSetFlow flow(V, F, ops, g, initial_phases, num_phases, options.flow, balloon_phase, std::move(constraints));
  auto extract = [&]() {
    // Every vertex next to another phase lies in a band: on large meshes the extraction looks only there, so it
    // costs O(band), not O(mesh). A plain edge scan is faster while the bands cover much of the mesh.
    const bool small_band = 4 * static_cast<int64_t>(flow.band_size()) < t.num_vertices;
    return extract_zero_level_set(V, F, t, flow.vertex_phases(), [&](int v, int phase) { return flow.phi(v, phase); },
                                  small_band ? &flow.band_vertices() : nullptr);
  };
  const ZeroLevelSet initial_curves = extract();
  // The input's boundaries: through the midpoints of the edges whose ends differ, as the flow would start from them.
  report.energy_before = curve_energy(
      extract_zero_level_set(V, F, t, input_phases,
                             [&](int v, int phase) { return input_phases(v) == phase ? -1.0 : 1.0; }),
      F, g);
  report.time_step = flow.time_step();
  report.mean_edge_length = flow.mean_edge_length();
  report.max_band_size = flow.band_size();
  report.seconds_precompute = seconds_since(start);

  // Algorithm 1, Steps 2-5.
  const auto flow_start = thread_seconds();
  std::vector<int> components_before;
  label_components(t, input_phases, components_before);
  ConvergenceMonitor convergence(V, t, options.flow, initial_curves, curve_energy(initial_curves, F, g),
                                 flow.mean_edge_length());
  int period_steps = 0;
  double bare_seconds = 0, bare_overhead = 0;
  std::vector<int> vanished_at(num_phases, -1);  // step at which each phase was first seen empty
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
    if (period_steps < options.flow.reinit_interval && !flow.band_exhausted() && step < max_steps)
      continue;
    // End of a period: convergence test (convergence.h), progress, then Step 1 again.
    // The yardstick of a step's cost: one bare operator pass over this period's bands (excluded from the timings).
    if (options.measure_bare_product) {
      const auto bare_start = thread_seconds();
      bare_seconds += flow.bare_product_seconds(2) * period_steps;
      bare_overhead += seconds_since(bare_start);
    }
    const auto period_start = thread_seconds();
    if (!flow.bounded()) flow.throw_diverged();
    const ZeroLevelSet current = extract();
    const double energy = curve_energy(current, F, g);
    const bool stationary = convergence.end_period(current, energy, period_steps * flow.time_step());
    report.energy_history.push_back(energy);
    for (int p = 0; p < num_phases; ++p)
      if (flow.phase_size(p) == 0 && vanished_at[p] < 0) vanished_at[p] = step;
    if (options.progress &&
        !options.progress(static_cast<double>(step) / std::max(1, max_steps), current))
      throw Cancelled();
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
  report.seconds_flow = seconds_since(flow_start) - bare_overhead;
  report.band_rebuilds = flow.band_rebuilds();
  report.mass_scaled_vertices = flow.mass_scaled_vertices();
  report.solver_iterations = flow.solver_iterations();
  report.solver_retries = flow.solver_retries();
  if (options.measure_bare_product)
    report.seconds_bare_product = report.steps > 0 ? bare_seconds / report.steps : flow.bare_product_seconds(2);

  // Output: curves, vertex and face labels in the caller's labels, topology events.
  const auto output_start = thread_seconds();
  const IntVector& phases = flow.vertex_phases();
  ZeroLevelSet curves = extract();
  const IntVector face_phase_out =
      face_labels_from_phases(F, phases, [&](int v, int phase) { return flow.phi(v, phase); });
  std::vector<int> components_after;
  const IntVector component = label_components(t, phases, components_after);
  components_after.resize(num_phases, 0);
  components_before.resize(num_phases, 0);
  result.vertex_labels.resize(t.num_vertices);
  if (options.single_level_set) {
    // Each component of a colour takes the original label most of its (originally same-coloured) vertices had.
    std::map<int, std::map<int, int>> votes;
    for (int v = 0; v < t.num_vertices; ++v)
      if (phase_of_label.at(initial_vertex_labels(v)) == phases(v)) ++votes[component(v)][initial_vertex_labels(v)];
    std::map<int, int> label_of_component;
    for (const auto& [c, count] : votes)
      label_of_component[c] = std::max_element(count.begin(), count.end(), [](auto& a, auto& b) {
                                return a.second < b.second;
                              })->first;
    for (int v = 0; v < t.num_vertices; ++v) {
      auto it = label_of_component.find(component(v));
      result.vertex_labels(v) = it != label_of_component.end() ? it->second : initial_vertex_labels(v);
    }
    result.face_labels.resize(t.num_faces);
    for (int f = 0; f < t.num_faces; ++f) {
      result.face_labels(f) = result.vertex_labels(F(f, 0));
      for (int k = 0; k < 3; ++k)
        if (phases(F(f, k)) == face_phase_out(f)) result.face_labels(f) = result.vertex_labels(F(f, k));
    }
    for (auto& c : curves.curves) {
      // Name each side by the label of a vertex of the first crossed face on that side.
      const CurvePoint& p = c.points.front();
      for (int k = 0; k < 3; ++k) {
        const int v = F(p.face, k);
        (phases(v) == c.label_a ? c.label_a : c.label_b) = result.vertex_labels(v);
      }
      if (c.label_a > c.label_b) std::swap(c.label_a, c.label_b);
    }
  } else {
    for (int v = 0; v < t.num_vertices; ++v) result.vertex_labels(v) = label_of_phase[phases(v)];
    result.face_labels.resize(t.num_faces);
    IntVector face_phases_final = face_phase_out;
    if (options.flow.keep_segments) {
      // A kept segment may be too small to win any face's area majority: give it the incident face where its phi
      // is smallest (deepest inside), so it survives in the face labels too.
      std::vector<char> has_face(num_phases, 0);
      for (int f = 0; f < t.num_faces; ++f) has_face[face_phases_final(f)] = 1;
      for (int v = 0; v < t.num_vertices; ++v) {
        const int p = phases(v);
        if (has_face[p]) continue;
        int best = t.vertex_faces[v][0];
        double best_phi = INFINITY;
        for (int f : t.vertex_faces[v]) {
          double sum = 0;
          for (int k = 0; k < 3; ++k) sum += flow.phi(F(f, k), p);
          if (sum < best_phi) best_phi = sum, best = f;
        }
        face_phases_final(best) = p;
        has_face[p] = 1;
      }
    }
    for (int f = 0; f < t.num_faces; ++f) result.face_labels(f) = label_of_phase[face_phases_final(f)];
    for (auto& c : curves.curves) {
      c.label_a = label_of_phase[c.label_a];
      c.label_b = label_of_phase[c.label_b];
      if (c.label_a > c.label_b) std::swap(c.label_a, c.label_b);
    }
    for (int p = 0; p < num_phases; ++p) {
      TopologyEvent event{"", label_of_phase[p], report.steps, components_before[p], components_after[p]};
      if (components_before[p] > 0 && components_after[p] == 0) {
        event.kind = "vanished";
        if (vanished_at[p] >= 0) event.step = vanished_at[p];
      }
      else if (components_after[p] > components_before[p]) event.kind = "split";
      else if (components_after[p] < components_before[p]) event.kind = "merged";
      if (!event.kind.empty()) report.events.push_back(event);
    }
    // Segments too small to own a vertex (DESIGN.md note 8b) are gone before the flow starts: report them too.
    for (int p = 0; p < num_phases; ++p)
      if (components_before[p] == 0) report.events.push_back({"vanished", label_of_phase[p], 0, 0, 0});
  }
  report.energy_after = curve_energy(curves, F, g);
  report.curve_count = static_cast<int>(curves.curves.size());
  for (const auto& c : curves.curves) report.curve_length += curve_length(c);
  report.band_size = flow.band_size();
  result.curves = std::move(curves);
  report.seconds_output = seconds_since(output_start);
  return result;
}

}  // namespace segrefine
