// LevelSetFlow's construction, time step and dispatch to its scheme (flow_scheme.h); the bands, reinitialisation
// and projection are in flow_bands.cpp.
#include "segrefine/level_set_flow.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>
#include <stdexcept>

#include "flow_scheme.h"
#include "flux_step.h"
#include "segrefine/cpu_clock.h"
#include "weak_form.h"

namespace segrefine {
namespace {

// The automatic step is stable at this fraction of the vertices; in the explicit scheme the stiffer ones get their
// mass scaled (they move slower, the steady state is the same). At the median, half the vertices run at their
// bound and strongly distorted meshes lose stability where |grad phi| varies across a vertex's faces (J rose 5%
// in a period).
constexpr double kStablePercentile = 0.95;
// ... but the step is never below the median vertex's stable step over this factor: on graded meshes (CAD models
// with long slivers, the poles of a surface of revolution) the 95th percentile is 10x the median or more, and the
// flow would need that many more steps. Up to a third of the vertices then get their mass scaled (each runs at
// its own stable rate: local time stepping; PSB 341/342 reach their stationary state in 900-2500 steps instead of
// not at all in 5000).
constexpr double kMaxStiffnessOverMedian = 3.0;
// The balloon and fidelity speeds are stepped explicitly in every scheme, so a step moves a front by at most this
// many mean edges (a Courant bound). The curvature step binds first unless the speed is large for the mesh: a
// balloon of 100 / radius on a coarse sphere, or a mesh in millimetres with the balloon of one in metres.
constexpr double kAreaSpeedCourant = 0.1;

// The one place the options choose the time stepping.
std::unique_ptr<FlowScheme> make_scheme(const SchemeContext& context) {
  if (context.options.divergence == Divergence::Paper) return make_paper_scheme(context);
  if (context.options.scheme == Scheme::SemiImplicit) return make_semi_implicit_scheme(context);
  return make_explicit_weak_scheme(context);
}

}  // namespace

LevelSetFlow::LevelSetFlow(const Vertices& V, const Faces& F, const DifferentialOperators& ops, const Vector& g,
                           const IntVector& vertex_phases, int num_phases, const FlowOptions& options,
                           std::vector<char> balloon_phase, FlowConstraints constraints, detail::FlowSwitches switches)
    : V_(V),
      F_(F),
      ops_(ops),
      g_(g),
      options_(options),
      switches_(switches),
      scheme_(make_scheme(SchemeContext{V, F, ops, g, options_, num_phases})),
      num_phases_(num_phases),
      balloon_phase_(std::move(balloon_phase)),
      constraints_(std::move(constraints)),
      vertex_phases_(vertex_phases) {
  const int n = ops.topology.num_vertices;
  // The options' limits are validate()'s (options_schema.h, called by refine()); epsilon is not a refine() option.
  if (!(options.epsilon > 0)) throw std::invalid_argument("epsilon must be positive");
  if (g.size() != n) throw std::invalid_argument("indicator g must have one value per vertex");
  if (balloon_phase_.empty()) balloon_phase_.assign(num_phases, 1);
  if (!constraints_.free_vertices.empty() && static_cast<int>(constraints_.free_vertices.size()) != n)
    throw std::invalid_argument("free_vertices must have one flag per vertex");
  if (constraints_.fidelity.size() != 0 &&
      (constraints_.fidelity.size() != n || constraints_.reference_phases.size() != n))
    throw std::invalid_argument("the fidelity term needs a rate and a reference phase per vertex");

  double max_edge = 0;
  for (Eigen::Index e = 0; e < ops.topology.edges.rows(); ++e) {
    const double length = (V.row(ops.topology.edges(e, 0)) - V.row(ops.topology.edges(e, 1))).norm();
    mean_edge_ += length;
    max_edge = std::max(max_edge, length);
  }
  mean_edge_ /= static_cast<double>(ops.topology.edges.rows());
  reach_ = (options.band_rings + 3) * max_edge;

  phase_size_.assign(num_phases, 0);
  phase_moved_.assign(num_phases, 0);
  for (int v = 0; v < n; ++v) {
    if (vertex_phases(v) < 0 || vertex_phases(v) >= num_phases)
      throw std::invalid_argument("vertex_phases must lie in 0 .. num_phases - 1");
    ++phase_size_[vertex_phases(v)];
  }
  local_index_.assign(n, -1);
  active_.assign(n, 0);
  shared_.assign(n, 0);
  band_slot_.assign(n, -1);
  phi_scratch_ = Vector::Zero(n);
  distance_scratch_ = Vector::Constant(n, INFINITY);
  row_bound_ = p1_row_bounds();
  dt_ = options.time_step > 0 ? options.time_step : automatic_time_step();
  scheme_->start(dt_, scheme_->scales_mass() && options.time_step == 0 ? &row_bound_ : nullptr);
  bands_.resize(num_phases);
  reinitialise();
}

LevelSetFlow::~LevelSetFlow() = default;

int LevelSetFlow::automatic_max_steps(bool curvature_travel) const {
  const int base = scheme_->implicit() ? kAutomaticSemiImplicitSteps : kAutomaticExplicitSteps;
  const double diagonal = (V_.colwise().maxCoeff() - V_.colwise().minCoeff()).norm();
  // Explicit steps are dt ~ h^2 long: a travel, not the mesh's quality, sets how many it takes.
  double travel_time = curvature_travel ? kCurvatureTravelTime * diagonal * diagonal : 0.0;
  const bool grows = std::find(balloon_phase_.begin(), balloon_phase_.end(), 1) != balloon_phase_.end();
  const bool shrinks = std::find(balloon_phase_.begin(), balloon_phase_.end(), 0) != balloon_phase_.end();
  if (options_.balloon != 0 && grows && shrinks)
    travel_time = std::max(travel_time, 2 * diagonal / std::abs(options_.balloon));
  return static_cast<int>(std::clamp(std::ceil(travel_time / dt_), static_cast<double>(base), 100.0 * base));
}

double LevelSetFlow::automatic_time_step() const {
  // Stable for all but the stiffest 5% of vertices (slivers); in the explicit weak scheme those get their lumped
  // mass scaled up, which slows them without moving the steady state.
  std::vector<double> bounds(row_bound_.data(), row_bound_.data() + row_bound_.size());
  const size_t q = static_cast<size_t>(kStablePercentile * (bounds.size() - 1));
  std::nth_element(bounds.begin(), bounds.begin() + q, bounds.end());
  double stiff = bounds[q];
  const double speed =
      std::abs(options_.balloon) + (constraints_.fidelity.size() ? constraints_.fidelity.maxCoeff() : 0);
  const double courant = speed > 0 ? kAreaSpeedCourant * mean_edge_ / speed : INFINITY;
  if (scheme_->implicit()) return std::min(options_.semi_implicit_scale * 2 / stiff, courant);
  if (scheme_->scales_mass()) {  // the mass scaling keeps the stiffer vertices stable
    const size_t m = bounds.size() / 2;
    std::nth_element(bounds.begin(), bounds.begin() + m, bounds.begin() + q);
    stiff = std::min(stiff, kMaxStiffnessOverMedian * bounds[m]);
  }
  const double stable = 2 / stiff;
  // The paper's rule needs the total curve length: about one mean edge per face where phases meet.
  int crossed = 0;
  for (Eigen::Index f = 0; f < F_.rows(); ++f)
    crossed +=
        vertex_phases_(F_(f, 0)) != vertex_phases_(F_(f, 1)) || vertex_phases_(F_(f, 1)) != vertex_phases_(F_(f, 2));
  const double length = crossed * mean_edge_;
  return std::min({length * length / 100, options_.explicit_stability * stable, courant});
}

// Per vertex, the Gershgorin bound sum_j |K_ij| / M_i on the eigenvalues of the P1 Laplacian M^-1 K: an explicit
// curvature-flow step at vertex i is stable for dt <= 2 / bound (with g <= 1 and |grad phi| ~ 1). On PSB meshes the
// largest bound is within 2x of the largest eigenvalue.
Vector LevelSetFlow::p1_row_bounds() const {
  const int n = ops_.topology.num_vertices;
  Vector row_sum = Vector::Zero(n), lumped = Vector::Zero(n);
  for (Eigen::Index f = 0; f < F_.rows(); ++f) {
    Vec3 basis[3];
    const double area = hat_gradients(V_, F_, static_cast<int>(f), basis);
    for (int a = 0; a < 3; ++a) {
      lumped(F_(f, a)) += area / 3;
      for (int b = 0; b < 3; ++b) row_sum(F_(f, a)) += area * std::abs(basis[a].dot(basis[b]));
    }
  }
  return row_sum.cwiseQuotient(lumped);
}

int LevelSetFlow::mass_scaled_vertices() const { return scheme_->mass_scaled_vertices(); }
int LevelSetFlow::solver_iterations() const { return scheme_->solver_iterations(); }
int LevelSetFlow::solver_retries() const { return scheme_->solver_retries(); }

int LevelSetFlow::evolved_rows() const {
  int rows = 0;
  for (const auto& band : bands_) rows += static_cast<int>(band.evolved.size());
  return rows;
}

int LevelSetFlow::mirrored_rows() const {
  int rows = 0;
  for (const auto& band : bands_) rows += static_cast<int>(band.mirrored.size());
  return rows;
}

double LevelSetFlow::phi(int v, int phase) const {
  const int slot = band_slot_[v];
  if (slot >= 0) {
    for (int e = entry_offset_[slot]; e < entry_offset_[slot + 1]; ++e)
      if (bands_[entry_band_[e]].phase == phase) return bands_[entry_band_[e]].phi(entry_local_[e]);
  }
  return vertex_phases_(v) == phase ? -reach_ : reach_;
}

void LevelSetFlow::step() {
  try {
    for (size_t b = 0; b < bands_.size(); ++b)
      if (bands_[b].updated_rows > 0) scheme_->step(static_cast<int>(b), bands_[b]);
  } catch (const SolveStalled& stalled) {
    throw_diverged(stalled.what());
  }
  for (auto& band : bands_)
    for (const auto& m : band.mirrored) band.phi(m.row) = -bands_[m.band].phi(m.local);
  project();
}

void LevelSetFlow::throw_diverged(const char* cause) const {
  // An explicit step above the mesh's stability limit makes phi grow without bound (then NaN), a semi-implicit one
  // can stall its solve; a caller's time_step gets no mass scaling, so that is the caller's option to change.
  const std::string why = cause ? cause : "phi not finite";
  std::ostringstream message;
  message << std::setprecision(3) << "the flow diverged: ";
  if (scheme_->instability())
    message << scheme_->instability();
  else if (options_.time_step > 0)
    message << "time_step " << options_.time_step << " is too large for this mesh (0 = the automatic step)";
  else
    throw std::runtime_error("the level-set flow diverged at its automatic step (" + why + ")");
  if (cause) message << " (" << cause << ")";
  throw std::invalid_argument(message.str());
}

bool LevelSetFlow::bounded() const {
  // Between reinitialisations phi stays within a few band reaches of its signed distances; a thousand reaches, or
  // not finite, is an unstable step growing without bound.
  for (const auto& band : bands_)
    if (band.phi.size() > 0 && !(band.phi.cwiseAbs().maxCoeff() <= 1000 * reach_)) return false;
  return true;
}

double LevelSetFlow::bare_product_seconds(int repeats) const {
  const size_t bands = bands_.size();
  std::vector<const SparseMatrix*> flux(bands), divergence(bands);
  std::vector<SparseMatrix> assembled(2 * bands);
  std::vector<Vector> grad(bands), div(bands);
  for (size_t b = 0; b < bands; ++b)
    scheme_->bare_operators(static_cast<int>(b), bands_[b], assembled[2 * b], assembled[2 * b + 1], flux[b],
                            divergence[b]);
  // A mean, like the steps it is compared with, so that a loaded machine's cache misses weigh on both alike; after
  // one untimed pass, as the steps run with the bands in cache.
  double sink = 0;
  double start = 0;
  for (int r = -1; r < repeats; ++r) {
    if (r == 0) start = thread_seconds();
    for (size_t b = 0; b < bands; ++b) {
      if (divergence[b]->rows() == 0) continue;
      grad[b].noalias() = *flux[b] * bands_[b].phi;
      div[b].noalias() = *divergence[b] * grad[b];
      sink += div[b](0);
    }
  }
  const double seconds = (thread_seconds() - start) / std::max(1, repeats);
  return sink == INFINITY ? 0 : seconds;  // sink keeps the products from being optimised away
}

}  // namespace segrefine
