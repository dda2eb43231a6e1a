// The geodesic active contour flow of Eq. 4 on several level sets at once (Algorithm 1, Steps 1-3).
//
// Any segmentation: one signed distance phi_a per phase (segment), negative inside, evolved independently in its
// own narrow band, then projected at every vertex by subtracting the mean of the two smallest values (Zhao, Chan,
// Merriman, Osher 1996; numerical note 8). Exactly one phase is negative at every vertex afterwards, so the phases
// partition the mesh with no gaps or overlaps, whatever the adjacency of the segments (junctions, odd cycles).
// phi is stored only in the bands: phase a keeps the vertices within band_rings + 2 rings of its boundary (paper
// mode; band_rings - 1 in the weak form). Where only two phases a < b meet, phi_b = -phi_a: b takes a's distances
// at each reinitialisation and, in the explicit weak scheme, a's steps (detail::FlowSwitches).
#pragma once

#include <memory>
#include <vector>

#include "segrefine/fast_marching.h"
#include "segrefine/flow_band.h"
#include "segrefine/operators.h"

namespace segrefine {

// How div(g grad U / |grad U|) of Eq. 4 is discretised, and with it |grad U| at the vertices.
enum class Divergence {
  // P1 finite-element weak form with lumped areas: negative semi-definite for any mesh, so no mode can grow;
  // |grad U| is the area-weighted mean of the face gradients' norms.
  Weak,
  // The paper's W_div (Eq. 10) of the paper's W_grad, |grad U| from W_grad: has growing modes on irregular meshes
  // (docs/design.md).
  Paper,
};

enum class Scheme {
  SemiImplicit,  // (I - dt A(U^n)) U^{n+1} = U^n over the band, by conjugate gradients (numerical note 6)
  Explicit,      // U^{n+1} = U^n + dt A(U^n) U^n, the paper's scheme
};

// The automatic step cap's base: a safety net converging runs do not reach. Where a balloon front can travel, the
// cap grows to the steps that travel takes (LevelSetFlow::automatic_max_steps).
constexpr int kAutomaticExplicitSteps = 10000;
constexpr int kAutomaticSemiImplicitSteps = 2000;
// A phase on this many vertices or fewer that wins no face is dissolved (LevelSetFlow::dissolve_faceless_phases).
constexpr int kMaxFacelessVertices = 8;
// A loop sliding under curve shortening to a neck a distance D away, with curvature ~ 1 / R, takes flow time of
// order D R <= diagonal^2; the dumbbell's loops take 0.014-0.02 diagonal^2 at two resolutions (docs/design.md).
constexpr double kCurvatureTravelTime = 0.1;

struct FlowOptions {
  Scheme scheme = Scheme::Explicit;
  Divergence divergence = Divergence::Weak;
  int band_rings = 5;        // Omega = the k-ring of the curves (Step 2); the paper uses 7 (docs/design.md)
  int reinit_interval = 40;  // reinitialise to signed distances every k steps (the paper: 20-40)
  // Hard cap (docs/design.md, "Convergence"); -1 = automatic (LevelSetFlow::automatic_max_steps), a safety net
  // that converging runs do not reach.
  int max_steps = -1;
  // Time step; 0 = automatic, from dt_stable = 2 / lambda, lambda the 95th percentile over vertices of Gershgorin
  // bounds on the P1 Laplacian's eigenvalues. Explicit: the paper's rule (1/100 of the squared total curve length)
  // clamped to explicit_stability * dt_stable; the stiffer vertices (slivers) get their lumped mass scaled so that
  // every vertex is stable: they move slower, the steady state is the same. A given time_step is used as is, with no
  // mass scaling (exact transients, e.g. curve-shortening rates; the step must then be stable). Semi-implicit:
  // semi_implicit_scale * dt_stable (stable at any step, but the linearised scheme moves strongly curved fronts too
  // slowly and merges fronts two edges apart at long steps).
  double time_step = 0;
  double explicit_stability = 0.9;
  double semi_implicit_scale = 10.0;
  // Balloon force nu, weighted by g: a front between a phase it grows and one it shrinks (LevelSetFlow's
  // balloon_phase) moves at nu g, toward the shrunk one for nu > 0.
  double balloon = 0;
  // No phase gives up its last vertex: segments shrink to a vertex but never vanish.
  bool keep_segments = false;
  double epsilon = 1e-3;  // |grad U| is regularised as sqrt(|grad U|^2 + epsilon^2) (numerical note 5)
  // Converged when, over `convergence_periods` consecutive reinitialisation periods, no edge crossing of the curves
  // moved more than convergence_tolerance mean edge lengths (scaled down for periods shorter in time than
  // reinit_interval steps of h^2, as explicit steps are), or J changed by less than 1% of that fraction.
  double convergence_tolerance = 0.02;
  int convergence_periods = 2;
};

// Where the refinement energy (boundary_search.h) confines and holds the fronts; empty members leave them free.
struct FlowConstraints {
  // #V: vertices whose phase may change; a vertex outside every tube keeps its phase, except between a phase and
  // unconfined_phase.
  std::vector<char> free_vertices;
  int unconfined_phase = -1;
  // #V fidelity lambda of J (the L1 term to the input): phase p's front at vertex v moves toward the input's
  // boundary with normal speed fidelity(v) fidelity_density(g(v)) (boundary_search.h: the search's density),
  // growing p where reference_phases(v) == p and shrinking it elsewhere.
  Vector fidelity;
  IntVector reference_phases;
};

namespace detail {
// How the flow does its work, for tests and benchmarks: the result is the same either way.
struct FlowSwitches {
  // Explicit weak scheme: where only phases a < b meet, phi_b = -phi_a after every projection, so phase a's step
  // gives phase b's too and b skips those rows (up to half the work of a step). false steps every phase everywhere.
  bool evolve_interfaces_once = true;
};
}  // namespace detail

class FlowScheme;

// The bands, their reinitialisation and the projection (flow_bands.cpp), the time step and the dispatch to the
// scheme (level_set_flow.cpp); the schemes behind FlowScheme (flow_scheme.h) evolve phi within a band.
class LevelSetFlow {
 public:
  // ---- construction
  //   ops            operators of (V, F)
  //   g              #V indicator in [0, 1] (Definition 3.5)
  //   vertex_phases  #V initial phase of every vertex, 0 .. num_phases-1
  //   balloon_phase  num_phases flags: 1 = the balloon grows the phase, 0 = it shrinks it (the unlabelled region), so
  //                  a front between the two moves at nu g and one between two grown phases feels none (empty = all 1)
  //   constraints    the tube and the fidelity term (none by default: the paper's flow)
  //   switches       how the work is done (tests and benchmarks)
  LevelSetFlow(const Vertices& V, const Faces& F, const DifferentialOperators& ops, const Vector& g,
               const IntVector& vertex_phases, int num_phases, const FlowOptions& options,
               std::vector<char> balloon_phase = {}, FlowConstraints constraints = {},
               detail::FlowSwitches switches = {});
  ~LevelSetFlow();

  // ---- methods
  // Resets phi to signed distances, seeded exactly from the zero crossings (numerical note 7), so the curves do not
  // move; where only the bands of phases a < b reach, phi_b = -phi_a (one march for both). A phase's band is
  // rebuilt around its current boundary when that front has moved two rings or more since it was built; otherwise
  // it is kept with its operators.
  void reinitialise();
  // One time step of every phase, then the projection.
  void step();
  // Without keep_segments: a phase on at most max_vertices vertices, all in the bands, that wins no face's area
  // majority gives them to its neighbours (it has vanished from the labels already).
  void dissolve_faceless_phases(int max_vertices = kMaxFacelessVertices);
  // True when a vertex on the last evolved ring of a band changed phase: reinitialise before the next step.
  bool band_exhausted() const { return band_exhausted_; }
  // False when phi left the band's range or is not finite (an unstable step); throw_diverged() says why (a
  // caller's too large time_step: std::invalid_argument), with `cause` when it is not that (a stalled solve).
  bool bounded() const;
  [[noreturn]] void throw_diverged(const char* cause = nullptr) const;

  const IntVector& vertex_phases() const { return vertex_phases_; }
  // Vertices currently in `phase`.
  int phase_size(int phase) const { return phase_size_[phase]; }
  // Level-set value of `phase` at vertex v; far from the phase's boundary, -/+ the band's reach.
  double phi(int v, int phase) const;
  int num_phases() const { return num_phases_; }
  // Vertices in at least one band, sorted; they include every vertex with a neighbour in another phase.
  const std::vector<int>& band_vertices() const { return band_vertices_; }
  int band_size() const { return static_cast<int>(band_vertices_.size()); }
  // Vertices slowed by selective mass scaling in the explicit scheme (their steady state is unchanged).
  int mass_scaled_vertices() const;
  // Rows (band vertices) the next step evolves, over all phases, and rows it takes from a lower phase's step
  // instead (detail::FlowSwitches::evolve_interfaces_once).
  int evolved_rows() const;
  int mirrored_rows() const;
  // Phase bands built, the first builds included.
  int band_rebuilds() const { return rebuilds_; }
  double time_step() const { return dt_; }
  // The cap of max_steps = -1: kAutomaticExplicitSteps or kAutomaticSemiImplicitSteps, raised (at most to 100x
  // that base: a bounded safety net) to the steps a travel needs: where a balloon front can travel (nu != 0 between
  // a phase it grows and one it shrinks), for a front at speed |nu| to cross the mesh's bounding-box diagonal
  // twice; with `curvature_travel` (the flow not confined to tubes), kCurvatureTravelTime of diagonal^2 of flow
  // time, the time scale of curve shortening over the mesh.
  int automatic_max_steps(bool curvature_travel) const;
  // Most Krylov iterations any semi-implicit solve needed so far.
  int solver_iterations() const;
  // Semi-implicit steps that had to be split into substeps.
  int solver_retries() const;
  double mean_edge_length() const { return mean_edge_; }
  // CPU seconds for one bare pass of the band operators (the flux then the divergence, one sparse product each per
  // phase over the rows and faces a step evolves, into the step's own buffers), the yardstick a step's cost is
  // compared with; mean of `repeats` passes after an untimed one. The explicit weak step keeps no matrices: they
  // are assembled here, outside the timing.
  double bare_product_seconds(int repeats) const;

 private:
  using Band = FlowBand;
  // flow_bands.cpp
  void crossing_faces(std::vector<std::vector<int>>& crossing) const;
  std::vector<std::vector<std::pair<int, double>>> corner_values(const std::vector<std::vector<int>>& crossing) const;
  bool rebuild_moved_bands(const std::vector<std::vector<int>>& crossing,
                           const std::vector<std::vector<std::pair<int, double>>>& corner_values);
  void redistance(Band& band, const std::vector<int>& crossing, const std::vector<std::pair<int, double>>& corners);
  void build_band(int b, const std::vector<std::pair<int, double>>& seeds);
  void index_bands();
  void share_interfaces();
  double area_speed(int phase, int v) const;
  void mirror_interfaces();
  void hold_rows();
  void project();
  // level_set_flow.cpp
  double automatic_time_step() const;
  Vector p1_row_bounds() const;

  // ---- members
  const Vertices& V_;
  const Faces& F_;
  const DifferentialOperators& ops_;
  const Vector& g_;
  FlowOptions options_;
  detail::FlowSwitches switches_;
  std::unique_ptr<FlowScheme> scheme_;  // the time stepping: the only place that depends on the mode
  int num_phases_;
  std::vector<char> balloon_phase_;
  FlowConstraints constraints_;
  IntVector vertex_phases_;
  std::vector<Band> bands_;
  bool initialised_ = false;
  bool band_exhausted_ = false;
  std::vector<char> phase_moved_;  // per phase: its front moved two rings or more from where its band was built
  int rebuilds_ = 0;
  Vector row_bound_;  // #V Gershgorin bounds of the P1 Laplacian (p1_row_bounds)
  double dt_ = 0, mean_edge_ = 0, reach_ = 0;

  // Per-vertex (band, local index) entries of the vertices in some band (CSR over band_vertices_).
  std::vector<int> band_vertices_, entry_offset_, entry_band_, entry_local_;
  std::vector<int> band_slot_;       // #V: position in band_vertices_, -1 outside every band
  std::vector<char> mirrored_slot_;  // per band vertex: its higher phase's row is mirrored (share_interfaces)

  // Scratch of size #V, reset after each use so that per-call work stays proportional to the band.
  std::vector<int> local_index_;
  std::vector<char> active_;
  Vector phi_scratch_, distance_scratch_;
  std::vector<int> touched_;
  std::vector<char> shared_;                 // #V scratch: vertices whose distance a lower phase gives
  std::vector<std::pair<int, int>> frozen_;  // (local index, entry of the lower phase) of those vertices
  std::vector<std::pair<int, double>> seeds_;
  FastMarchingWorkspace fmm_workspace_;
  std::vector<std::pair<int, int>> changed_;  // (vertex, new phase) found by a projection
  std::vector<int> phase_size_;               // vertices per phase (for keep_segments)
};

}  // namespace segrefine
