#include "segrefine/report_json.h"

#include <iterator>
#include <nlohmann/json.hpp>

namespace segrefine {

std::string report_json(const RefineResult& result) {
  const RefineReport& r = result.report;
  // ordered_json: the keys stay in this reading order in the file.
  nlohmann::ordered_json events = nlohmann::ordered_json::array();
  for (const auto& e : r.events)
    events.push_back({{"kind", e.kind},
                      {"label", e.label},
                      {"step", e.step},
                      {"components_before", e.components_before},
                      {"components_after", e.components_after}});
  // Vertices per FitKind (local_fit.h), in its order.
  const char* const kFitKinds[] = {"quadratic", "quadratic_two_ring", "linear", "linear_two_ring"};
  nlohmann::ordered_json fit_kinds = nlohmann::ordered_json::object();
  for (size_t k = 0; k < r.fit_kind_counts.size() && k < std::size(kFitKinds); ++k)
    fit_kinds[kFitKinds[k]] = r.fit_kind_counts[k];
  const nlohmann::ordered_json report = {
      {"steps", r.steps},
      {"max_steps", r.max_steps},
      {"converged", r.converged},
      {"reason", r.reason},
      // CPU seconds of the engine's thread; steps, reinitialise and periods are the parts of flow, search is part of
      // precompute.
      {"seconds",
       {{"precompute", r.seconds_precompute},
        {"flow", r.seconds_flow},
        {"output", r.seconds_output},
        {"search", r.seconds_search},
        {"steps", r.seconds_steps},
        {"reinitialise", r.seconds_reinitialise},
        {"periods", r.seconds_periods},
        {"bare_product", r.seconds_bare_product},
        {"total", r.seconds_precompute + r.seconds_flow + r.seconds_output}}},
      {"search",
       {{"tubes", r.search_tubes},
        {"faces_changed", r.search_faces_changed},
        {"sweeps", r.search_sweeps},
        {"fidelity", r.fidelity},
        {"vanishing_depth", r.vanishing_depth}}},
      {"band_size", r.band_size},
      {"max_band_size", r.max_band_size},
      {"reinitialisations", r.reinitialisations},
      {"band_rebuilds", r.band_rebuilds},
      {"mass_scaled_vertices", r.mass_scaled_vertices},
      {"solver_iterations", r.solver_iterations},
      {"solver_retries", r.solver_retries},
      {"working_faces", r.working_faces},
      {"time_step", r.time_step},
      {"gamma", r.gamma},
      {"mean_edge_length", r.mean_edge_length},
      {"curve_count", r.curve_count},
      {"curve_length", r.curve_length},
      {"junctions", result.curves.junctions.size()},
      {"energy_before", r.energy_before},
      {"energy_after", r.energy_after},
      {"energy_history", r.energy_history},
      {"fit_kinds", fit_kinds},
      {"events", events},
  };
  return report.dump(2) + "\n";
}

}  // namespace segrefine
