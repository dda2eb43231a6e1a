// Segmentation refinement (Algorithm 1): the top-level call shared by the Python module, the command line, the
// add-on and the benchmarks.
#pragma once

#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "segrefine/boundary_search.h"
#include "segrefine/colour.h"
#include "segrefine/concavity.h"
#include "segrefine/level_set_flow.h"
#include "segrefine/zero_level_set.h"

namespace segrefine {

enum class Criterion {
  Concavity,     // g of Eq. 5 from the minimal principal curvature (the minima rule)
  Constriction,  // g = 1: curvature flow, curves settle at local constrictions (Section 7.2)
  Colour,        // g from the colour gradient (Section 7.1): RefineOptions::vertex_colours
  Custom,        // g given by the caller (RefineOptions::indicator)
};

struct RefineOptions {
  Criterion criterion = Criterion::Concavity;
  ConcavityOptions concavity;
  Colours vertex_colours;  // #V sRGB in [0, 1], used with Criterion::Colour (corner colours: see colour.h)
  ColourOptions colour;
  Vector indicator;  // #V g in [0, 1], used with Criterion::Custom
  FlowOptions flow;
  // The refinement energy's search tube and fidelity (boundary_search.h); width 0 and fidelity 0 give the paper's
  // pure flow of Eq. 4.
  SearchOptions search;
  // The paper's single level set U with alternating signs: only for segmentations whose adjacency graph is
  // two-colourable (kept to compare against; the default handles any segmentation).
  bool single_level_set = false;
  // Called every reinitialisation period with the fraction done (ConvergenceMonitor::progress, or the steps over
  // the cap if further; 1 at the stationary state) and the current curves; returning false cancels (refine then
  // throws Cancelled).
  std::function<bool(double, const ZeroLevelSet&)> progress;
};

// The refinement energy's fidelity when the caller sets none. An indicator with contrast (concavity, colour,
// custom) has creases to find: a boundary leaves its place only for one clearly better (g below 0.4 of its own),
// which keeps good boundaries where they are. g = 1 (constriction) has no crease, only length: a loop must be free
// to travel to a neck, so the fidelity there only keeps a boundary from sliding for a gain below 2%.
double automatic_fidelity(Criterion criterion);

// Whether the flow stays in the search tubes. With a contrasted indicator the tube is the stated distance a boundary
// may move. g = 1 (constriction) has only length, and the search's global cut would take a loop to the shortest
// place in its tube, its segment's core, not to the nearest neck: there the search stays in its tube and the flow,
// which follows the length downhill, may then move any vertex outside the segments' cores (search_boundaries'
// confine_flow).
bool flow_confined_to_tubes(Criterion criterion);

struct Cancelled : std::runtime_error {
  Cancelled() : std::runtime_error("refinement cancelled") {}
};

struct TopologyEvent {
  std::string kind;  // "vanished", "split" or "merged"
  int label = -1;
  // vanished: end of the period in which it was first seen empty (single_level_set: the last step; its phases are
  // colours), 0 for a segment too small to own a vertex (components_before = 0); split/merged: the last step
  int step = 0;
  int components_before = 0, components_after = 0;
};

struct RefineReport {
  int steps = 0;
  int max_steps = 0;  // the step cap used (FlowOptions::max_steps resolved)
  bool converged = false;
  std::string reason;  // "stationary" (zero set stopped moving), "no boundaries" (one segment) or "step cap"
  // CPU seconds of the calling thread (cpu_clock.h): wall time on an idle machine, not inflated by other jobs.
  // seconds_search (the boundary search) is part of seconds_precompute.
  double seconds_precompute = 0, seconds_search = 0, seconds_flow = 0, seconds_output = 0;
  double seconds_steps = 0;         // parts of seconds_flow: flow steps, reinitialisations, and the end-of-period
  double seconds_reinitialise = 0;  // work (curve extraction, convergence test, energy, progress callback)
  double seconds_periods = 0;
  double seconds_bare_product = 0;  // one bare band operator pass, averaged like the steps; 0 unless measured
                                    // (detail::RefineSwitches)
  int band_size = 0;                // vertices in the bands at the end (largest over the run in max_band_size)
  int max_band_size = 0;
  int reinitialisations = 0;
  int band_rebuilds = 0;         // phase bands built, the first builds included
  int mass_scaled_vertices = 0;  // vertices slowed for explicit stability (LevelSetFlow::mass_scaled_vertices)
  int solver_iterations = 0;     // semi-implicit: most iterations of any linear solve
  int solver_retries = 0;        // semi-implicit: steps split into substeps after a stalled solve
  // Faces of the mesh refined: the input's, or more where its long edges were split (working_mesh.h); the other
  // counts and lengths are that mesh's.
  int working_faces = 0;
  double time_step = 0, gamma = 0, mean_edge_length = 0;
  int curve_count = 0;
  double curve_length = 0;
  int search_tubes = 0, search_faces_changed = 0, search_sweeps = 0;  // SearchResult's counts
  double fidelity = 0;                         // the fidelity used (the caller's, or automatic_fidelity)
  double vanishing_depth = 0;                  // SearchResult's: segments no deeper may vanish (mesh units)
  double energy_before = 0, energy_after = 0;  // J of Eq. 2 over all curves (before: the input's boundaries)
  std::vector<double> energy_history;          // J after each reinitialisation period
  std::vector<int> fit_kind_counts;            // vertices per FitKind
  std::vector<TopologyEvent> events;
};

struct RefineResult {
  IntVector face_labels;    // #F refined labels (area majority, numerical note 12); -1 stays "unlabelled"
  IntVector vertex_labels;  // #V
  ZeroLevelSet curves;      // the refined boundaries, labelled with the caller's labels
  Vector indicator;         // #V g used
  RefineReport report;
};

// Refines the segmentation face_labels (#F, labels >= 0, or -1 for unlabelled faces; a label's faces need not be
// connected). Throws std::invalid_argument for invalid meshes, labels or options.
RefineResult refine(const Vertices& V, const Faces& F, const IntVector& face_labels, const RefineOptions& options);

namespace detail {
// Switches for tests and benchmarks: they change how refine() does its work or what it measures, not its result.
struct RefineSwitches {
  FlowSwitches flow;
  // Measure the bare-product yardstick (RefineReport::seconds_bare_product) every period. It assembles the bands'
  // operators as sparse matrices, work the flow itself does not need.
  bool measure_bare_product = false;
};
RefineResult refine(const Vertices& V, const Faces& F, const IntVector& face_labels, const RefineOptions& options,
                    const RefineSwitches& switches);
}  // namespace detail

// J of Eq. 2: the length of the curves weighted by g interpolated along them.
double curve_energy(const ZeroLevelSet& curves, const Faces& F, const Vector& g);

}  // namespace segrefine
